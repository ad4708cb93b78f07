"""The left-right mirror of what the learner trains on (a1_core/mirror.py): mirrored replay samples, and the mirror
that the actor's symmetry loss (`--mirror-loss`, training/sac.py) compares the policy with.

Mirrored samples (`mirror_fraction`): each sample of a batch is replaced, with that probability, by its mirror
image. The paper's reward is the same for a sample and its mirror (every term is a norm, a square or a mean over
legs, and the imitation reference moves with the phase), so a mirrored transition is one the robot could have made,
up to the trunk's 2 mm lateral centre-of-mass offset in the URDF. Off-policy learners can train on it as on their
own data: the critics and the actor then see both sides of every state, and a gait's mirror is as good to them as
the gait. Which samples are mirrored is drawn from the replay buffer's generator, so a resumed run draws the same.
Both are deviations from the paper's recipe (docs/deviations.md).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch
from a1_core import convention as cv
from a1_core.actions import ActionBounds
from a1_core.layouts import Layout
from a1_core.mirror import check_action_mirror, observation_mirror, task_phase_shift
from a1_core.tasks import TaskSpec

from training.replay import Batch

POLAR_SIGNS = torch.tensor([1.0, -1.0, 1.0])  # the heading-frame velocity kept for relabelling


class SampleMirror:
    """The mirror image of stored observations (the environment's layout, the critics'), of actions and measured
    joint positions, and of the kept velocity. The joints' mirror is its own transpose (a signed permutation that
    undoes itself), which the hand-written gradient of the symmetry loss relies on.

    Refused, as a ValueError: a gait with no mirror image (whether or not the phase is observed, since the reward
    reads the schedule), and actions that do not mirror."""

    def __init__(self, layout: Layout, task: TaskSpec, bounds: ActionBounds) -> None:
        task_phase_shift(task)
        check_action_mirror(bounds)
        self.obs_matrix_t = torch.from_numpy(observation_mirror(layout, task).T.astype(np.float32))
        self.joint_index = torch.from_numpy(cv.JOINT_MIRROR_INDEX)
        self.joint_sign = torch.from_numpy(cv.JOINT_MIRROR_SIGN.astype(np.float32))
        joints = np.eye(cv.NUM_JOINTS)[cv.JOINT_MIRROR_INDEX] * cv.JOINT_MIRROR_SIGN[:, None]
        if not np.array_equal(joints, joints.T):
            raise ValueError("the joint mirror is not its own transpose: a1_core/convention.py's mirror is wrong")

    def observations(self, obs: torch.Tensor) -> torch.Tensor:
        return obs @ self.obs_matrix_t

    def joints(self, values: torch.Tensor) -> torch.Tensor:
        return values.index_select(-1, self.joint_index) * self.joint_sign

    def mirrored(self, batch: Batch) -> Batch:
        """Every sample of `batch` mirrored; rewards and terminations stay as they are."""
        return replace(
            batch,
            obs=self.observations(batch.obs),
            next_obs=self.observations(batch.next_obs),
            action=self.joints(batch.action),
            joint_position=self.joints(batch.joint_position),
            velocity=batch.velocity * POLAR_SIGNS,
        )


class BatchMirror(SampleMirror):
    """Mirrors a chosen share of a batch's samples."""

    def __init__(self, layout: Layout, task: TaskSpec, bounds: ActionBounds, fraction: float) -> None:
        if not 0.0 < fraction <= 1.0:
            raise ValueError(f"mirror_fraction {fraction} is not in (0, 1]: give a share such as 0.5")
        super().__init__(layout, task, bounds)
        self.fraction = fraction

    def apply(self, batch: Batch, rng: np.random.Generator) -> Batch:
        """`batch` with each sample mirrored with probability `fraction` (drawn from `rng`)."""
        chosen = torch.from_numpy(rng.random(len(batch.reward)) < self.fraction)
        mirrored = self.mirrored(batch)
        rows = chosen[:, None]
        return Batch(
            obs=torch.where(rows, mirrored.obs, batch.obs),
            action=torch.where(rows, mirrored.action, batch.action),
            reward=batch.reward,
            next_obs=torch.where(rows, mirrored.next_obs, batch.next_obs),
            done=batch.done,
            joint_position=torch.where(rows, mirrored.joint_position, batch.joint_position),
            velocity=torch.where(rows, mirrored.velocity, batch.velocity),
        )
