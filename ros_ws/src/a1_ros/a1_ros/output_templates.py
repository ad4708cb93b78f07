"""Pre-serialised JointTargets and PolicyStep: what the policy node sends every control step.

A policy's layout fixes every size and name in both messages, so each is serialised once with
sentinel values (a1_ros.cdr_templates) and packed with the step's numbers; the bytes decode to the
messages `joint_targets_msg` and `policy_step_msg` build (tested).
"""

from __future__ import annotations

import numpy as np
from a1_core import convention as cv
from a1_msgs.msg import JointTargets, PolicyStep

from a1_ros import ros_io
from a1_ros.cdr_templates import SENTINEL_STEP, STAMP_BLOCK, Block, CdrTemplate, sentinel_stamp, sentinels, stamp_fields

STEP_ARRAYS = ("observation", "network_output", "action", "joint_targets")  # PolicyStep's float64 arrays


def joint_targets_msg(ns: int, step: int, q: np.ndarray, safe_hold: bool) -> JointTargets:
    """Targets for control step `step`, clamped to the joint limits."""
    msg = JointTargets(
        joint_names=list(cv.JOINT_NAMES), position=cv.clamp_to_limits(q).tolist(), step=step, safe_hold=safe_hold
    )
    msg.header.stamp = ros_io.to_time(ns)
    return msg


def policy_step_msg(
    ns: int, step: int, labels: list[str], sizes: list[int], obs, network_output, action, joint_targets
) -> PolicyStep:
    msg = PolicyStep(
        step=step,
        layout_names=list(labels),
        layout_sizes=list(sizes),
        observation=np.asarray(obs, dtype=np.float64).tolist(),
        network_output=np.asarray(network_output, dtype=np.float64).tolist(),
        action=np.asarray(action, dtype=np.float64).tolist(),
        joint_targets=np.asarray(joint_targets, dtype=np.float64).tolist(),
        safe_hold=False,
    )
    msg.header.stamp = ros_io.to_time(ns)
    return msg


class PolicyOutputTemplates:
    """Serialised /a1/joint_targets (not safe-hold) and /a1/policy_step for one policy layout."""

    def __init__(self, labels: list[str], sizes: list[int]) -> None:
        self.labels, self.sizes = list(labels), list(sizes)
        position = sentinels(1.5e6, cv.NUM_JOINTS)
        targets = JointTargets(joint_names=list(cv.JOINT_NAMES), position=position, step=SENTINEL_STEP)
        targets.header.stamp = sentinel_stamp()
        blocks: dict[str, Block] = {"stamp": STAMP_BLOCK, "step": ("I", [SENTINEL_STEP]), "position": ("12d", position)}
        self._targets = CdrTemplate(targets, blocks)
        self._step: CdrTemplate | None = None
        self._step_sizes: tuple[int, ...] = ()

    def targets(self, ns: int, step: int, q: np.ndarray) -> bytes:
        position = cv.clamp_to_limits(q).tolist()
        return self._targets.pack(stamp=stamp_fields(ns), step=(int(step),), position=position)

    def policy_step(self, ns: int, step: int, obs, network_output, action, joint_targets) -> bytes:
        arrays = [np.asarray(a, dtype=np.float64).ravel() for a in (obs, network_output, action, joint_targets)]
        sizes = tuple(len(a) for a in arrays)
        if self._step is None or sizes != self._step_sizes:
            self._step, self._step_sizes = self._policy_step_template(sizes), sizes
        fields = {name: a.tolist() for name, a in zip(STEP_ARRAYS, arrays, strict=True) if len(a)}
        return self._step.pack(stamp=stamp_fields(ns), step=(int(step),), **fields)

    def _policy_step_template(self, sizes: tuple[int, ...]) -> CdrTemplate:
        values = {
            name: sentinels(1.6e6 + 1e5 * i, n) for i, (name, n) in enumerate(zip(STEP_ARRAYS, sizes, strict=True))
        }
        msg = PolicyStep(step=SENTINEL_STEP, layout_names=self.labels, layout_sizes=self.sizes, **values)
        msg.header.stamp = sentinel_stamp()
        blocks: dict[str, Block] = {"stamp": STAMP_BLOCK, "step": ("I", [SENTINEL_STEP])}
        blocks.update({name: (f"{len(v)}d", v) for name, v in values.items() if v})
        return CdrTemplate(msg, blocks)
