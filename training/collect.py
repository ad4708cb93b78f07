"""Experience collection shared by the worker processes and the demonstration phase.

A Collector steps one environment with any action function and returns transitions in the replay
buffer's fields plus the finished episodes' (return, length, mean forward speed). Episodes run on
across calls, so a call is a slice of experience, not an episode.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from tqdm import tqdm

from training.replay import ReplayBuffer

Episode = tuple[float, int, float]  # return, length, mean forward velocity (m/s)


class Collector:
    def __init__(self, env, seed: int | None = None) -> None:
        self.env = env
        self.obs, self.info = env.reset(seed=seed)
        self._return, self._length, self._distance = 0.0, 0, 0.0

    def collect(
        self, steps: int, act: Callable[[np.ndarray, dict[str, Any]], np.ndarray], desc: str | None = None
    ) -> tuple[dict[str, np.ndarray], list[Episode]]:
        """`steps` transitions with actions from act(obs, info); `desc` shows a progress bar."""
        out: dict[str, list] = {name: [] for name in ReplayBuffer.FIELDS}
        episodes: list[Episode] = []
        counter = tqdm(range(steps), desc=desc, unit="step", leave=False) if desc else range(steps)
        for _ in counter:
            action = act(self.obs, self.info)
            next_obs, reward, terminated, truncated, next_info = self.env.step(action)
            velocity = next_info["velocity"]  # the velocity term's frame (training/env.py)
            for name, value in (
                ("obs", self.obs),
                ("action", action),
                ("reward", reward),
                ("next_obs", next_obs),
                ("done", float(terminated)),
                ("joint_position", self.info["joint_position"]),
                ("velocity", velocity),
            ):
                out[name].append(value)
            self._return += reward
            self._length += 1
            self._distance += float(velocity[0])
            self.obs, self.info = next_obs, next_info
            if terminated or truncated:
                episodes.append((self._return, self._length, self._distance / self._length))
                self._return, self._length, self._distance = 0.0, 0, 0.0
                self.obs, self.info = self.env.reset()
        return {name: np.asarray(values, dtype=np.float32) for name, values in out.items()}, episodes
