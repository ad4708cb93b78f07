"""The simulator fixture (a1_sim.testing)."""

from a1_sim.testing import make_sim, rollout  # noqa: F401 - fixtures and helpers for the tests here
