"""Mirrored replay samples: each sample of a batch is replaced, with probability `mirror_fraction`, by its
left-right mirror image (a1_core/mirror.py).

The paper's reward is the same for a sample and its mirror (every term is a norm, a square or a mean over legs, and
the imitation reference moves with the phase), so a mirrored transition is one the robot could have made, up to
the trunk's 2 mm lateral centre-of-mass offset in the URDF. Off-policy learners can train on it as on their own
data: the critics and the actor then see both sides of every state, and a gait's mirror is as good to them as the
gait. Which samples are mirrored is drawn from the replay buffer's generator, so a resumed run draws the same.
A deviation from the paper's recipe (docs/deviations.md).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch
from a1_core import convention as cv
from a1_core.actions import ActionBounds
from a1_core.layouts import Layout
from a1_core.mirror import check_action_mirror, observation_mirror
from a1_core.tasks import TaskSpec

from training.replay import Batch

POLAR_SIGNS = torch.tensor([1.0, -1.0, 1.0])  # the heading-frame velocity kept for relabelling


class BatchMirror:
    """Mirrors a chosen share of a batch's samples: observations (the environment's layout, the critics'), actions
    and measured joint positions, the kept velocity; rewards and terminations stay as they are."""

    def __init__(self, layout: Layout, task: TaskSpec, bounds: ActionBounds, fraction: float) -> None:
        if not 0.0 < fraction <= 1.0:
            raise ValueError(f"mirror_fraction {fraction} is not in (0, 1]: give a share such as 0.5")
        check_action_mirror(bounds)
        self.fraction = fraction
        self.obs_matrix_t = torch.from_numpy(observation_mirror(layout, task).T.astype(np.float32))
        self.joint_index = torch.from_numpy(cv.JOINT_MIRROR_INDEX)
        self.joint_sign = torch.from_numpy(cv.JOINT_MIRROR_SIGN.astype(np.float32))

    def joints(self, values: torch.Tensor) -> torch.Tensor:
        return values.index_select(-1, self.joint_index) * self.joint_sign

    def mirrored(self, batch: Batch) -> Batch:
        """Every sample of `batch` mirrored."""
        return replace(
            batch,
            obs=batch.obs @ self.obs_matrix_t,
            next_obs=batch.next_obs @ self.obs_matrix_t,
            action=self.joints(batch.action),
            joint_position=self.joints(batch.joint_position),
            velocity=batch.velocity * POLAR_SIGNS,
        )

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
