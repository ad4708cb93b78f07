"""Replay buffer in preallocated float32 arrays, sampled with a seeded generator."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch


@dataclass
class Batch:
    obs: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    next_obs: torch.Tensor
    done: torch.Tensor  # 1 where the episode terminated (not where it was truncated)
    joint_position: torch.Tensor  # measured filtered joint positions at obs, for the smoothing loss
    velocity: torch.Tensor  # true heading-frame base velocity after the step, for relabelling the reward

    @classmethod
    def concat(cls, first: Batch, second: Batch) -> Batch:
        """One batch holding `first`'s samples, then `second`'s."""
        return cls(*(torch.cat([getattr(first, f), getattr(second, f)]) for f in ReplayBuffer.FIELDS))


class ReplayBuffer:
    FIELDS = ("obs", "action", "reward", "next_obs", "done", "joint_position", "velocity")

    def __init__(self, capacity: int, obs_dim: int, action_dim: int = 12, seed: int = 0) -> None:
        self.capacity = capacity
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.action = np.zeros((capacity, action_dim), np.float32)
        self.reward = np.zeros(capacity, np.float32)
        self.done = np.zeros(capacity, np.float32)
        self.joint_position = np.zeros((capacity, 12), np.float32)
        self.velocity = np.zeros((capacity, 3), np.float32)
        self.has_velocity = True  # False after loading a buffer saved before velocities were kept
        self.size = 0
        self.cursor = 0
        self.rng = np.random.default_rng(seed)

    def add_many(self, **arrays: np.ndarray) -> None:
        count = len(arrays["reward"])
        for start in range(0, count, self.capacity):
            chunk = {k: v[start : start + self.capacity] for k, v in arrays.items()}
            n = len(chunk["reward"])
            idx = (self.cursor + np.arange(n)) % self.capacity
            for name in self.FIELDS:
                getattr(self, name)[idx] = chunk[name]
            self.cursor = int((self.cursor + n) % self.capacity)
            self.size = min(self.size + n, self.capacity)

    def sample(self, batch_size: int) -> Batch:
        idx = self.rng.integers(0, self.size, size=batch_size)
        return Batch(*(torch.from_numpy(getattr(self, name)[idx]) for name in self.FIELDS))

    def state(self) -> dict[str, np.ndarray]:
        """Filled part of the buffer, for resumable checkpoints."""
        out = {name: getattr(self, name)[: self.size] for name in self.FIELDS}
        out["meta"] = np.array([self.size, self.cursor], np.int64)
        return out

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        size, cursor = (int(v) for v in state["meta"])
        self.has_velocity = "velocity" in state
        for name in self.FIELDS:
            if name in state:
                getattr(self, name)[:size] = state[name]
        self.size, self.cursor = size, cursor
