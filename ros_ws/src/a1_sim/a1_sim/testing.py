"""Test helpers for code that drives the simulator: simulators are expensive, so tests build them on demand and
the fixture closes every one it made. Used by a1_sim's own tests and the suite in tests/."""

from __future__ import annotations

import numpy as np
import pytest

from a1_sim.config import SimConfig
from a1_sim.simulator import A1Simulator


@pytest.fixture
def make_sim():
    made: list[A1Simulator] = []

    def factory(**overrides) -> A1Simulator:
        sim = A1Simulator(SimConfig.from_dict(overrides))
        made.append(sim)
        return sim

    yield factory
    for sim in made:
        sim.close()


def rollout(sim: A1Simulator, steps: int, targets: np.ndarray) -> np.ndarray:
    """Positions and orientations of the base after each control step, for comparisons."""
    out = []
    for _ in range(steps):
        sim.step(targets)
        gt = sim.ground_truth()
        out.append(np.concatenate([gt.base_position, gt.base_orientation, gt.base_linear_velocity]))
    return np.array(out)
