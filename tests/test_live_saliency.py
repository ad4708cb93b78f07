"""Live saliency: the per-state importance published for each step equals the offline tool's on the bag."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from a1_bag.bagfile import deserialize, read_messages
from a1_core.controller import PolicyController
from a1_saliency import saliency as sal
from a1_saliency.attribution import actor_saliency_g
from a1_saliency.bagdata import load_episode

from tests.graph_helpers import LOCKSTEP_CONFIG, ros_env, stack_run, wobbly_policy

pytestmark = pytest.mark.slow


def test_live_saliency_equals_the_offline_analysis_of_the_recorded_bag(tmp_path):
    policy = wobbly_policy(tmp_path / "policy", scale=0.2)
    bag = tmp_path / "bag"
    result = stack_run(
        ros_env(tmp_path), str(LOCKSTEP_CONFIG), "--policy", str(policy), "--duration", "1", "--live-saliency",
        "--record", str(bag),
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    messages, _ = read_messages(bag, {"/a1/saliency"})
    live = {m.step: m for m in (deserialize(x) for x in messages)}
    episode = load_episode(bag)
    controller = PolicyController.load(policy)
    g = actor_saliency_g(controller.actor.to(torch.float64), torch.as_tensor(episode.observations), 25).numpy()
    groups = sal.Groups.from_entries(episode.entries)
    assert len(live) >= 25 and set(live) <= set(range(len(g)))
    for step, msg in live.items():
        assert list(msg.names) == groups.names
        offline = [g[step][groups.columns[n]].mean() for n in groups.names]
        np.testing.assert_allclose(msg.importance, offline, rtol=1e-9, atol=1e-12)
        assert abs(sum(msg.share) - 1.0) < 1e-9 and msg.share[groups.names.index("phase")] == 0.0
