"""Policy checkpoints: safetensors weights plus JSON metadata; loading never executes code.

A policy folder holds `policy.safetensors` and `policy.json`. The metadata carries everything a
deployment needs to rebuild the exact observation and action mapping: input layout, estimator
settings, action bounds, joint order, task, gait period, rates and provenance.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from a1_sim.convention import JOINT_NAMES
from safetensors.torch import load_file, save_file

from a1_policy.actions import ActionBounds
from a1_policy.estimator import EstimatorConfig
from a1_policy.layouts import Layout
from a1_policy.network import GaussianActor

FORMAT = "a1-policy/1"
WEIGHTS_FILE = "policy.safetensors"
METADATA_FILE = "policy.json"


class CheckpointError(ValueError):
    """A policy folder that cannot be used, with a message naming the problem and the fix."""


@dataclass
class PolicyMetadata:
    task: str
    layout: Layout
    action_bounds: ActionBounds
    estimator: EstimatorConfig
    hidden: tuple[int, ...] = (256, 256)
    physics_rate_hz: float = 1000.0
    produced_by: dict[str, Any] = field(default_factory=dict)

    @property
    def gait_period(self) -> float:
        return self.estimator.gait_period

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "task": self.task,
            "joint_names": list(JOINT_NAMES),
            "layout": self.layout.to_dict(),
            "action_bounds": self.action_bounds.to_dict(),
            "estimator": self.estimator.to_dict(),
            "network": {"obs_dim": self.layout.size, "hidden": list(self.hidden), "action_dim": len(JOINT_NAMES)},
            "gait_period": self.gait_period,
            "rates": {"control_hz": self.estimator.control_rate_hz, "physics_hz": self.physics_rate_hz},
            "produced_by": self.produced_by,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "policy.json") -> PolicyMetadata:
        if data.get("format") != FORMAT:
            raise CheckpointError(f"{source}: format '{data.get('format')}' is not '{FORMAT}'; re-export the policy")
        if list(data.get("joint_names", [])) != list(JOINT_NAMES):
            raise CheckpointError(
                f"{source}: joint order {data.get('joint_names')} differs from the canonical {list(JOINT_NAMES)}"
            )
        try:
            layout = Layout.from_dict(data["layout"])
            bounds = ActionBounds.from_dict(data["action_bounds"])
            estimator = EstimatorConfig.from_dict(data["estimator"])
            hidden = tuple(int(h) for h in data["network"]["hidden"])
            return cls(
                task=str(data["task"]),
                layout=layout,
                action_bounds=bounds,
                estimator=estimator,
                hidden=hidden,
                physics_rate_hz=float(data.get("rates", {}).get("physics_hz", 1000.0)),
                produced_by=dict(data.get("produced_by", {})),
            )
        except KeyError as missing:
            raise CheckpointError(f"{source}: metadata lacks {missing}; re-export the policy") from None
        except ValueError as bad:
            raise CheckpointError(f"{source}: {bad}") from None


def save_policy(folder: str | Path, actor: GaussianActor, metadata: PolicyMetadata) -> Path:
    """Write weights and metadata to `folder` (created if needed)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if actor.obs_dim != metadata.layout.size:
        raise CheckpointError(f"actor input {actor.obs_dim} does not match layout size {metadata.layout.size}")
    tensors = {name: t.detach().to(torch.float32).contiguous().cpu() for name, t in actor.state_dict().items()}
    save_file(tensors, str(folder / WEIGHTS_FILE), metadata={"format": FORMAT})
    (folder / METADATA_FILE).write_text(json.dumps(metadata.to_dict(), indent=2) + "\n")
    return folder


def load_policy(folder: str | Path) -> tuple[GaussianActor, PolicyMetadata]:
    """Load a policy folder; raises CheckpointError with a one-line reason on any problem."""
    folder = Path(folder)
    meta_path, weights_path = folder / METADATA_FILE, folder / WEIGHTS_FILE
    if not meta_path.is_file() or not weights_path.is_file():
        raise CheckpointError(f"{folder} is not a policy folder: it needs {METADATA_FILE} and {WEIGHTS_FILE}")
    try:
        data = json.loads(meta_path.read_text())
    except json.JSONDecodeError as err:
        raise CheckpointError(f"{meta_path}: not valid JSON ({err.msg} at line {err.lineno})") from None
    metadata = PolicyMetadata.from_dict(data, str(meta_path))
    actor = GaussianActor(metadata.layout.size, metadata.hidden)
    try:
        tensors = load_file(str(weights_path))
    except Exception as err:  # safetensors raises several types for corrupt files
        raise CheckpointError(f"{weights_path}: unreadable safetensors file ({err})") from None
    expected = {k: tuple(v.shape) for k, v in actor.state_dict().items()}
    found = {k: tuple(v.shape) for k, v in tensors.items()}
    if expected != found:
        raise CheckpointError(
            f"{weights_path}: weights {found} do not fit layout size {metadata.layout.size} "
            f"with hidden {list(metadata.hidden)} (expected {expected})"
        )
    actor.load_state_dict(tensors)
    actor.eval()
    return actor, metadata


def standing_policy(task: str, layout: Layout, bounds: ActionBounds, estimator: EstimatorConfig) -> GaussianActor:
    """A network whose deterministic action is the nominal standing pose for any input.

    Used by the demo and tests before trained policies exist: output weights zero, biases set so
    that tanh(mean) maps onto the nominal joint angles.
    """
    from a1_sim.convention import NOMINAL_POSE

    actor = GaussianActor(layout.size)
    target = np.clip(bounds.to_action(NOMINAL_POSE), -0.999, 0.999)
    with torch.no_grad():
        last = actor.net[-1]
        last.weight.zero_()
        last.bias[: actor.action_dim] = torch.as_tensor(np.arctanh(target), dtype=torch.float32)
        last.bias[actor.action_dim :] = -5.0
    return actor
