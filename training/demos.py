"""Scripted controllers (reference gaits, a self-righting routine): demonstrations that seed SAC's
replay buffer and initialise its actor.

Why: from the standing start, SAC with the paper's reward finds trotting in place (reference foot
contact, upright, no fall) long before forward motion. The velocity RBF (alpha -18.42 around
0.5 m/s) is nearly flat at 0 m/s, so two 2-core sessions (440k steps) never left the spot. An
open-loop gait built from the task's own reference contact schedule walks forward at about 0.4 m/s
in this simulator and scores more than the in-place trot (return 147-150 against 141). Its
transitions show the critic what forward motion is worth, and behaviour cloning gives the actor a
starting gait. The reward, the action space and SAC are unchanged; the scripted gait only seeds.

The gait, per leg: while the reference schedule has the leg in swing, the hip pitch moves from
`stride` behind the nominal pose to `stride` ahead and the knee bends by up to `lift`; in stance the
hip pitch moves back. Commands lead the schedule by `lead` control steps (the PD loop lags).

Balance recovery has no schedule to follow, so its script is closed-loop on the gravity vector
(`ScriptedRecovery`): SAC from random poses found no way up in 200k steps (0 of 3 test poses),
while this routine rolls the robot onto its feet from the back and both sides.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np
import torch
from a1_core import convention as cv
from a1_core.tasks import TaskSpec, for_kind, reference_contact
from tqdm import tqdm

from training.collect import Collector

_GRID = 480  # phase samples for finding each leg's swing and stance windows


class Script(Protocol):
    """A scripted controller: canonical joint targets for control step `step` (of the episode) given
    the estimator's feedback states (what a deployed policy could also see)."""

    def joint_targets(self, step: int, states: dict[str, np.ndarray] | None = None) -> np.ndarray: ...


@dataclass(frozen=True)
class ScriptedGait:
    """The task's reference schedule as joint targets. With `pitch_gain`, every hip pitch also moves by
    pitch_gain * g_x (g in the body frame): open loop, the pace falls backwards from two of its key
    poses, and -1 keeps it up from four of its five starts."""

    task: TaskSpec
    steps_per_cycle: int
    stride: float = 0.3  # rad of hip pitch either side of nominal
    lift: float = 0.35  # rad of extra knee bend at mid-swing
    lead: int = 1  # control steps the commands run ahead of the schedule
    pitch_gain: float = 0.0  # rad of hip pitch per unit of the gravity vector's forward component

    def __post_init__(self) -> None:
        if self.task.gait is None:
            raise ValueError("scripted demonstrations exist for gaits only, not for balance recovery")

    @cached_property
    def _schedule(self) -> tuple[np.ndarray, np.ndarray]:
        """Per control step of the cycle and per leg: in swing, and progress 0..1 through the window."""
        grid = (np.arange(_GRID) + 0.5) / _GRID
        gait = self.task.gait
        if gait is None:  # refused at construction
            raise ValueError("scripted demonstrations exist for gaits only")
        contact = np.array([reference_contact(gait, p) for p in grid])  # [grid, 4]
        swing = np.zeros((self.steps_per_cycle, cv.NUM_LEGS), dtype=bool)
        progress = np.zeros((self.steps_per_cycle, cv.NUM_LEGS))
        for step in range(self.steps_per_cycle):
            index = int(step / self.steps_per_cycle * _GRID) % _GRID
            swing[step] = ~contact[index]
            for leg in range(cv.NUM_LEGS):
                same = contact[:, leg] == contact[index, leg]
                back = next((k for k in range(_GRID) if not same[(index - k - 1) % _GRID]), _GRID)
                ahead = next((k for k in range(_GRID) if not same[(index + k + 1) % _GRID]), _GRID)
                progress[step, leg] = (back + 0.5) / (back + ahead + 1)
        return swing, progress

    def joint_targets(self, step: int, states: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """Open loop unless `pitch_gain` is set, which reads the gravity vector from `states`."""
        swing_table, progress_table = self._schedule
        index = (step + self.lead) % self.steps_per_cycle
        swing, progress = swing_table[index], progress_table[index]
        q = cv.NOMINAL_POSE.astype(np.float64).copy().reshape(4, 3)
        q[:, 0] = 0.0
        hip = np.where(swing, -np.cos(np.pi * progress), np.cos(np.pi * progress))
        q[:, 1] += self.stride * hip
        q[:, 2] += np.where(swing, self.lift * np.sin(np.pi * progress), 0.0)
        if self.pitch_gain:
            if states is None:
                raise ValueError("a ScriptedGait with pitch_gain is closed-loop: it needs the estimator's states")
            q[:, 1] += self.pitch_gain * float(states["gravity_vector"][0])
        return q.ravel()


_LEFT_LEGS, _RIGHT_LEGS = np.array([0, 2]), np.array([1, 3])  # FL RL, FR RR


@dataclass(frozen=True)
class ScriptedRecovery:
    """Self-righting by the gravity vector g (body frame): upright enough, stand in the nominal pose;
    on its back, or on a side, one leg pose for the legs on the lower side and one for the upper.

    The lower side is the one g points to (left when g_y >= 0); hip rolls are mirrored for the right
    side. Each leg pose is (hip roll, hip pitch, knee) in rad for the left side. The poses were found
    by random search in this simulator over the three test poses and twelve random drops
    (`scripts/search_recovery_script.py`)."""

    back_lower: tuple[float, float, float] = (-0.8, -4.05, 2.61)
    back_upper: tuple[float, float, float] = (0.37, -2.22, 1.61)
    side_lower: tuple[float, float, float] = (0.74, -2.57, 2.57)
    side_upper: tuple[float, float, float] = (0.0, -1.91, 2.61)
    upright_cos: float = 0.7  # stand once -g_z (cosine of the tilt) exceeds this
    back_cos: float = 0.5  # on its back while g_z exceeds this

    def joint_targets(self, step: int, states: dict[str, np.ndarray] | None = None) -> np.ndarray:
        if states is None:
            raise ValueError("ScriptedRecovery is closed-loop: it needs the estimator's states")
        g = np.asarray(states["gravity_vector"], dtype=np.float64)
        q = cv.NOMINAL_POSE.astype(np.float64).copy().reshape(4, 3)
        if -g[2] > self.upright_cos:
            return q.ravel()
        side = 1.0 if g[1] >= 0.0 else -1.0
        lower, upper = (_LEFT_LEGS, _RIGHT_LEGS) if side > 0 else (_RIGHT_LEGS, _LEFT_LEGS)
        on_back = g[2] > self.back_cos
        for legs, pose in (
            (lower, self.back_lower if on_back else self.side_lower),
            (upper, self.back_upper if on_back else self.side_upper),
        ):
            q[legs] = (side * pose[0], pose[1], pose[2])
        return cv.clamp_to_limits(q.ravel())


def demonstration_script(
    task: TaskSpec, steps_per_cycle: int, stride: float, lift: float, pitch_gain: float = 0.0
) -> Script:
    """The task's scripted controller: the reference gait, or the self-righting routine for recovery."""
    make = for_kind(SCRIPTS_BY_KIND, task, "training.demos.SCRIPTS_BY_KIND")
    return make(task, steps_per_cycle, stride, lift, pitch_gain)


SCRIPTS_BY_KIND: dict[str, Callable[[TaskSpec, int, float, float, float], Script]] = {  # one per TASK_KINDS
    "gait": lambda task, steps, stride, lift, gain: ScriptedGait(
        task, steps, stride=stride, lift=lift, pitch_gain=gain
    ),
    "recovery": lambda task, steps, stride, lift, gain: ScriptedRecovery(),
}


def collect_demonstrations(env, gait: Script, steps: int, noise: float, seed: int) -> tuple[dict, list]:
    """Roll the scripted controller out with Gaussian action noise; transitions in the replay buffer's fields,
    the clean scripted actions (for behaviour cloning, as `clean_action`) and the episodes'
    (return, length, speed)."""
    rng = np.random.default_rng(seed)
    clean_actions: list[np.ndarray] = []

    def act(obs: np.ndarray, info: dict) -> np.ndarray:
        targets = gait.joint_targets(info["step"], env.estimator.states)
        clean = np.clip(env.bounds.to_action(targets), -1.0, 1.0)
        clean_actions.append(clean)
        return np.clip(clean + rng.normal(0.0, noise, clean.shape), -1.0, 1.0)

    data, episodes = Collector(env, seed=seed).collect(steps, act, desc="demonstrations")
    data["clean_action"] = np.asarray(clean_actions, dtype=np.float32)
    return data, episodes


def behaviour_clone(
    actor, obs: np.ndarray, actions: np.ndarray, updates: int, log_std: float = np.log(0.1), seed: int = 0
) -> float:
    """Fit the actor's deterministic action tanh(mean) to the scripted actions, and its log-std to
    `log_std` (a modest exploration noise, so SAC's first samples still walk). Returns the final MSE."""
    generator = torch.Generator().manual_seed(seed)
    x, y = torch.as_tensor(obs), torch.as_tensor(actions)
    optimiser = torch.optim.Adam(actor.parameters(), lr=1e-3)
    mse = torch.tensor(float("nan"))
    for _ in tqdm(range(updates), desc="behaviour cloning", unit="update", leave=False):
        idx = torch.randint(0, len(x), (256,), generator=generator)
        mean, std_log = actor(x[idx])
        mse = ((torch.tanh(mean) - y[idx]) ** 2).mean()
        loss = mse + 0.1 * ((std_log - log_std) ** 2).mean()
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
    return float(mse.detach())
