"""Experience collection shared by the worker processes and the demonstration phase.

A Collector steps one environment with any action function and returns transitions in the replay
buffer's fields plus the finished episodes' (return, length, mean forward speed). Episodes run on
across calls, so a call is a slice of experience, not an episode.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from typing import Any

import numpy as np
from tqdm import tqdm

from training.replay import ReplayBuffer

Episode = tuple[float, int, float]  # return, length, mean forward velocity (m/s)
Act = Callable[[np.ndarray, dict[str, Any]], np.ndarray]


class Collector:
    def __init__(self, env, seed: int | None = None) -> None:
        self.env = env
        self.obs, self.info = env.reset(seed=seed)
        self._return, self._length, self._distance = 0.0, 0, 0.0
        self._term_sums: dict[str, float] = {}  # each reward term (before weighting) summed since the last take
        self._term_steps = 0

    def take_term_means(self) -> dict[str, float]:
        """Each reward term's mean over the steps collected since the last call (its learning curve's point)."""
        means = {name: total / self._term_steps for name, total in self._term_sums.items()} if self._term_steps else {}
        self._term_sums, self._term_steps = {}, 0
        return means

    def collect(self, steps: int, act: Act, desc: str | None = None) -> tuple[dict[str, np.ndarray], list[Episode]]:
        """`steps` transitions with actions from act(obs, info); `desc` shows a progress bar."""
        counter = tqdm(range(steps), desc=desc, unit="step", leave=False) if desc else range(steps)
        return self._run(act, iter(counter).__next__, stop_at_episode_end=False)

    def collect_episodes(self, min_steps: int, act: Act, seed: int) -> tuple[dict[str, np.ndarray], list[Episode]]:
        """Whole episodes, starting afresh from a reset seeded with `seed`, until at least `min_steps`
        transitions: what one epoch of the paper's loop collects. The result depends only on the
        policy, `seed` and the action function's own seeding, so a resumed run repeats it exactly."""
        self.env.sim.seed_noise(seed)
        self.obs, self.info = self.env.reset(seed=seed)
        self._return, self._length, self._distance = 0.0, 0, 0.0
        self._term_sums, self._term_steps = {}, 0  # the terms' means cover this call's steps alone
        remaining = iter(range(min_steps))
        return self._run(act, remaining.__next__, stop_at_episode_end=True)

    def _run(
        self, act: Act, tick: Callable[[], int], stop_at_episode_end: bool
    ) -> tuple[dict[str, np.ndarray], list[Episode]]:
        """Step until `tick` runs out (StopIteration), and with `stop_at_episode_end` on to the end of
        that episode."""
        out: dict[str, list] = {name: [] for name in ReplayBuffer.FIELDS}
        episodes: list[Episode] = []
        exhausted = False
        while True:
            if not exhausted:
                try:
                    tick()
                except StopIteration:
                    exhausted = True
            if exhausted and (not stop_at_episode_end or self._length == 0):
                break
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
            for name, value in next_info["terms"].items():
                self._term_sums[name] = self._term_sums.get(name, 0.0) + float(value)
            self._term_steps += 1
            self.obs, self.info = next_obs, next_info
            if terminated or truncated:
                episodes.append((self._return, self._length, self._distance / self._length))
                self._return, self._length, self._distance = 0.0, 0, 0.0
                self.obs, self.info = self.env.reset()
        return {name: np.asarray(values, dtype=np.float32) for name, values in out.items()}, episodes


def validation_starts_digest(task, count: int) -> str:
    """A digest of the `count` validation starts training's test episodes run: their mean return chooses best/, so a
    continuation over other starts (changed in the code since) cannot compare its returns with the saved best."""
    starts = []
    for index in range(count):
        name, pose = task.evaluation_case(index, "validation")
        place = (pose.height, pose.roll, pose.pitch, pose.yaw, pose.x, pose.y)
        starts.append([name, *(float(v) for v in place), *(float(q) for q in pose.joints)])
    return hashlib.sha256(json.dumps(starts).encode()).hexdigest()[:16]


def run_test_episodes(env, count: int, act: Act) -> list[Episode]:
    """`count` episodes from the task's validation starts (they pick `best/`; never those eval.json reports:
    gaits the stand, joints perturbed; recovery its back and sides, tilted and moved), acting with `act` (the
    deterministic policy); environment rewards, before any scaling."""
    episodes: list[Episode] = []
    for index in range(count):
        _, pose = env.task.evaluation_case(index, "validation")
        obs, info = env.reset(options={"pose": pose})
        total, length, distance, done = 0.0, 0, 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(act(obs, info))
            total += reward
            length += 1
            distance += float(info["velocity"][0])
            done = terminated or truncated
        episodes.append((total, length, distance / length))
    return episodes
