"""Deterministic episodes of a policy from its task's test starts, in the training environment with a chosen
reward: what the reward and velocity studies score (the reward does not change the dynamics)."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from a1_policy.checkpoint import PolicyMetadata
from a1_policy.controller import PolicyController
from a1_sim.config import SimConfig

from training.env import A1LocomotionEnv


def deterministic_test_episodes(folder: str, reward: str, episodes: int) -> tuple[PolicyMetadata, list[list[tuple]]]:
    """The policy's metadata and, per episode, each step's (reward, info) under `reward` ("project" or "paper")."""
    controller = PolicyController.load(folder)
    meta = controller.metadata
    env = A1LocomotionEnv(
        meta.task, meta.layout, SimConfig(seed=0), meta.estimator, reward=reward, action_bounds=meta.action_bounds
    )
    runs: list[list[tuple[float, dict[str, Any]]]] = []
    try:
        for index in range(episodes):
            _, pose = env.task.evaluation_case(index)
            obs, _ = env.reset(options={"pose": pose})
            steps, done = [], False
            while not done:
                with torch.no_grad():
                    action = controller.actor.deterministic(torch.as_tensor(obs, dtype=torch.float32)[None])[0]
                obs, r, terminated, truncated, info = env.step(action.numpy().astype(np.float64))
                steps.append((float(r), info))
                done = terminated or truncated
            runs.append(steps)
    finally:
        env.close()
    return meta, runs
