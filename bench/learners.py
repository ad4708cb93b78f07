"""Gradient steps per second on one core: our SAC at batch 128 against stable-baselines3's, and
CrossQ (the crossq recipe's batch 256, at several critic widths) against both in the same run."""

from __future__ import annotations

import time
from dataclasses import replace

import gymnasium as gym
import numpy as np
import torch

from training.agents import make_agent
from training.replay import ReplayBuffer
from training.sac import SAC, SACConfig

OBS, ACT = 66, 12


def _filled_buffer() -> ReplayBuffer:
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
    return buffer


def _ours(updates: int, autograd: bool = False, config: SACConfig | None = None) -> float:
    """Updates per second of the learner `config` names (SAC's hand-written gradients, or its
    `update_autograd`; CrossQ)."""
    config = config or SACConfig(update_path="manual")
    buffer = _filled_buffer()
    agent = make_agent(OBS, torch.full((ACT,), -1.0), torch.full((ACT,), 1.0), config)
    update = agent.update
    if autograd:
        if not isinstance(agent, SAC):
            raise ValueError("only SAC has an autograd twin of its update")
        update = agent.update_autograd
    for _ in range(20):
        update(buffer.sample(config.batch_size))
    start = time.perf_counter()
    for _ in range(updates):
        update(buffer.sample(config.batch_size))
    return updates / (time.perf_counter() - start)


class _Dummy(gym.Env):
    observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (ACT,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(OBS, np.float32), {}

    def step(self, action):
        return np.random.normal(size=OBS).astype(np.float32), float(np.random.rand()), False, False, {}


def _sb3(updates: int, batch: int = 128) -> float:
    from stable_baselines3 import SAC as SB3SAC

    model = SB3SAC(
        "MlpPolicy",
        _Dummy(),
        batch_size=batch,
        learning_starts=0,
        buffer_size=20_000,
        policy_kwargs={"net_arch": [256, 256]},
        device="cpu",
        seed=0,
        verbose=0,
    )
    rng = np.random.default_rng(0)
    buffer = model.replay_buffer
    if buffer is None:
        raise RuntimeError("stable-baselines3 made no replay buffer")
    for _ in range(20_000 // 500):
        obs = rng.normal(size=(500, 1, OBS)).astype("f")
        for i in range(500):
            buffer.add(
                obs[i],
                obs[i],
                rng.uniform(-1, 1, (1, ACT)).astype("f"),
                np.array([rng.random()]),
                np.array([False]),
                [{}],
            )
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(folder=None, format_strings=[]))
    model.train(gradient_steps=20, batch_size=batch)
    start = time.perf_counter()
    model.train(gradient_steps=updates, batch_size=batch)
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


def crossq_vs_sac(updates: int = 200, repeats: int = 3) -> dict:
    """CrossQ as the crossq recipe runs it (batch 256, actor every third update) at critic widths 256
    (the recipe's), 512 and 1024, and DroQ as the droq recipe runs it (per critic update), against our SAC at
    batch 128 (the paper recipe's) and at 256, and stable-baselines3's SAC at 256; medians of `repeats` rounds,
    all in one run."""
    from training.recipes import crossq_config, droq_config

    torch.set_num_threads(1)
    recipe = crossq_config(task="trot", states="full").sac
    configs = {
        "sac_batch_128": SACConfig(update_path="manual"),
        "sac_batch_256": SACConfig(batch_size=256, update_path="manual"),
        **{f"crossq_critic_{w}": replace(recipe, critic_hidden=(w, w)) for w in (256, 512, 1024)},
        "droq_critic_256": droq_config(task="trot", states="full").sac,  # per critic update (20 per env step)
    }
    samples: dict[str, list[float]] = {name: [] for name in [*configs, "sb3_sac_batch_256"]}
    for _ in range(repeats):
        for name, config in configs.items():
            samples[name].append(_ours(updates, config=config))
        samples["sb3_sac_batch_256"].append(_sb3(updates, batch=256))
    rates = {name: round(float(np.median(v)), 1) for name, v in samples.items()}
    return {
        "updates_per_s": rates,
        "crossq_256_vs_sac_128": round(rates["crossq_critic_256"] / rates["sac_batch_128"], 3),
        "crossq_256_vs_sb3_256": round(rates["crossq_critic_256"] / rates["sb3_sac_batch_256"], 3),
        "crossq_1024_vs_256": round(rates["crossq_critic_1024"] / rates["crossq_critic_256"], 3),
        "droq_256_vs_sb3_256": round(rates["droq_critic_256"] / rates["sb3_sac_batch_256"], 3),
        "threads": 1,
    }
