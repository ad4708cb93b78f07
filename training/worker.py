"""Environment worker process: steps its own simulator with the latest actor weights.

The learner sends weights and a step count; the worker answers with the transitions. Episodes
continue across requests, so a request is a slice of experience, not an episode.
"""

from __future__ import annotations

import os
from multiprocessing.connection import Connection
from typing import Any

import numpy as np


def worker_main(conn: Connection, run: dict[str, Any], worker_seed: int) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)
    from a1_policy.estimator import EstimatorConfig
    from a1_policy.network import GaussianActor
    from a1_sim.config import SimConfig

    from training.config import RunConfig
    from training.env import A1LocomotionEnv
    from training.rewards import heading_velocity

    cfg = RunConfig.from_dict(run)
    layout = cfg.layout
    env = A1LocomotionEnv(
        cfg.task,
        layout,
        SimConfig(scenario=cfg.scenario, seed=worker_seed),
        EstimatorConfig(contact_mode=cfg.contact_mode, gait_period=cfg.gait_period),
        init_mode=cfg.init_mode,
        seed=worker_seed,
    )
    actor = GaussianActor(layout.size, cfg.sac.hidden)
    torch.manual_seed(worker_seed)
    rng = np.random.default_rng(worker_seed + 1)
    obs, info = env.reset()
    episode_return, episode_length, episode_distance = 0.0, 0, 0.0
    while True:
        message = conn.recv()
        if message is None:
            break
        weights, steps, random_actions = message
        if weights is not None:
            actor.load_state_dict({k: torch.from_numpy(v) for k, v in weights.items()})
        out = {k: [] for k in ("obs", "action", "reward", "next_obs", "done", "joint_position", "velocity")}
        episodes: list[tuple[float, int, float]] = []  # return, length, mean forward velocity
        for _ in range(steps):
            if random_actions:
                action = rng.uniform(-1.0, 1.0, 12)
            else:
                with torch.no_grad():
                    action = actor.sample(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))[0][0].numpy()
            next_obs, reward, terminated, truncated, next_info = env.step(action)
            out["obs"].append(obs)
            out["action"].append(action)
            out["reward"].append(reward)
            out["next_obs"].append(next_obs)
            out["done"].append(float(terminated))
            out["joint_position"].append(info["joint_position"])
            velocity = heading_velocity(next_info["truth"])
            out["velocity"].append(velocity)
            episode_return += reward
            episode_length += 1
            episode_distance += float(velocity[0])
            obs, info = next_obs, next_info
            if terminated or truncated:
                episodes.append((episode_return, episode_length, episode_distance / episode_length))
                episode_return, episode_length, episode_distance = 0.0, 0, 0.0
                obs, info = env.reset()
        conn.send(({k: np.asarray(v, dtype=np.float32) for k, v in out.items()}, episodes))
    env.close()
