"""SAC gradient steps per second on one core at batch 128, ours against stable-baselines3's."""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
import torch

from training.replay import ReplayBuffer
from training.sac import SAC, SACConfig

OBS, ACT = 66, 12


def _ours(updates: int, autograd: bool = False) -> float:
    """Updates per second of training.sac (its hand-written gradients, or `update_autograd`)."""
    buffer = ReplayBuffer(20_000, OBS, seed=0)
    n = 20_000
    rng = np.random.default_rng(0)
    buffer.add_many(
        obs=rng.normal(size=(n, OBS)).astype("f"),
        action=rng.uniform(-1, 1, (n, ACT)).astype("f"),
        reward=rng.random(n).astype("f"),
        next_obs=rng.normal(size=(n, OBS)).astype("f"),
        done=np.zeros(n, "f"),
        joint_position=rng.normal(size=(n, 12)).astype("f"),
        velocity=rng.normal(size=(n, 3)).astype("f"),
    )
    sac = SAC(OBS, torch.full((ACT,), -1.0), torch.full((ACT,), 1.0), SACConfig())
    update = sac.update_autograd if autograd else sac.update
    for _ in range(20):
        update(buffer.sample(128))
    start = time.perf_counter()
    for _ in range(updates):
        update(buffer.sample(128))
    return updates / (time.perf_counter() - start)


class _Dummy(gym.Env):
    observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (ACT,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(OBS, np.float32), {}

    def step(self, action):
        return np.random.normal(size=OBS).astype(np.float32), float(np.random.rand()), False, False, {}


def _sb3(updates: int) -> float:
    from stable_baselines3 import SAC as SB3SAC

    model = SB3SAC(
        "MlpPolicy",
        _Dummy(),
        batch_size=128,
        learning_starts=0,
        buffer_size=20_000,
        policy_kwargs={"net_arch": [256, 256]},
        device="cpu",
        seed=0,
        verbose=0,
    )
    rng = np.random.default_rng(0)
    for _ in range(20_000 // 500):
        obs = rng.normal(size=(500, 1, OBS)).astype("f")
        for i in range(500):
            model.replay_buffer.add(
                obs[i],
                obs[i],
                rng.uniform(-1, 1, (1, ACT)).astype("f"),
                np.array([rng.random()]),
                np.array([False]),
                [{}],
            )
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(folder=None, format_strings=[]))
    model.train(gradient_steps=20, batch_size=128)
    start = time.perf_counter()
    model.train(gradient_steps=updates, batch_size=128)
    return updates / (time.perf_counter() - start)


def sac_vs_sb3(updates: int = 300, repeats: int = 3) -> dict:
    torch.set_num_threads(1)
    ours, autograd, sb3 = [], [], []
    for _ in range(repeats):
        ours.append(_ours(updates))
        autograd.append(_ours(updates, autograd=True))
        sb3.append(_sb3(updates))
    o, a, s = float(np.median(ours)), float(np.median(autograd)), float(np.median(sb3))
    return {
        "ours_updates_per_s": round(o, 1),
        "autograd_updates_per_s": round(a, 1),
        "sb3_updates_per_s": round(s, 1),
        "ratio": round(o / s, 3),
        "autograd_ratio": round(a / s, 3),
        "goal_ratio": 2.0,
        "batch": 128,
        "hidden": [256, 256],
        "threads": 1,
    }
