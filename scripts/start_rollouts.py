"""Deterministic episodes of a policy from its task's validation starts (not the held-out test starts eval.json
reports), in the training environment with a chosen reward: what the reward and velocity studies score (the reward
does not change the dynamics)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from a1_core.controller import PolicyController
from a1_core.policy_metadata import PolicyMetadata
from a1_sim.config import SimConfig

from training.env import A1LocomotionEnv

# the trotting behaviours the studies compare: walking, the from-scratch policy, standing still
COMPARED_POLICIES = {
    "policies/seeded/trot_full": "seeded trot (cloned from a script, then SAC)",
    "policies/scratch/trot_full": "from scratch, paper recipe, velocity scale 0.25 m/s, stopped at 650k steps",
    "policies/stand_full": "a standing network (not trained): no gait at all",
}


def deterministic_validation_episodes(
    folder: str, reward: str, episodes: int
) -> tuple[PolicyMetadata, list[list[tuple]]]:
    """The policy's metadata and, per episode, each step's (reward, info) under `reward` ("project" or "paper")."""
    controller = PolicyController.load(folder)
    meta = controller.metadata
    env = A1LocomotionEnv(
        meta.task, meta.layout, SimConfig(seed=0), meta.estimator, reward=reward, action_bounds=meta.action_bounds
    )
    runs: list[list[tuple[float, dict[str, Any]]]] = []
    try:
        for index in range(episodes):
            _, pose = env.task.evaluation_case(index, "validation")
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


def study_policies(score: Callable[[str], dict[str, Any]], out: Path, episodes: int) -> dict[str, dict[str, Any]]:
    """`score(folder)` of each compared policy that is present, with its description, written to
    OUT/summary.json (the study's README is generated from that file)."""
    results = {
        folder: {"what": what, **score(folder)}
        for folder, what in COMPARED_POLICIES.items()
        if Path(folder, "policy.json").exists()
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps({"episodes": episodes, "policies": results}, indent=2) + "\n")
    return results
