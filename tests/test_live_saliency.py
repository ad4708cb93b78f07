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
    # every step the policy took: the simulation waits for the saliency node (which loads torch and the policy,
    # slower than a one-second lockstep run on a loaded machine), and the node works off its queue before it stops
    steps = {s.step for s in (deserialize(x) for x in read_messages(bag, {"/a1/policy_step"})[0]) if not s.safe_hold}
    assert len(steps) >= 25 and set(live) == steps, f"importance for {len(live)} of {len(steps)} steps\n{result.stdout}"
    assert steps <= set(range(len(g)))
    for step, msg in live.items():
        assert list(msg.names) == groups.names
        offline = [g[step][groups.columns[n]].mean() for n in groups.names]
        np.testing.assert_allclose(msg.importance, offline, rtol=1e-9, atol=1e-12)
        assert abs(sum(msg.share) - 1.0) < 1e-9 and msg.share[groups.names.index("phase")] == 0.0


def test_a_step_of_another_layout_is_skipped_never_a_dead_node(tmp_path):
    """The groups come from the policy the node loaded, not from the first message: a step recorded with other
    inputs (another policy on the topic, mismatched name and size lists) is skipped with a warning."""
    import rclpy
    from a1_msgs.msg import PolicyStep
    from a1_policy.saliency_node import SaliencyNode

    policy = wobbly_policy(tmp_path / "policy", scale=0.2)
    rclpy.init(args=["--ros-args", "-p", f"policy:={policy}"])
    node = SaliencyNode()
    try:
        published: list = []
        node.pub.publish = published.append
        size = node.controller.layout.size
        for names, sizes in ((["gravity_vector", "phase"], [3]), (["x[-a]"], [size]), (["gravity_vector"], [size])):
            node._on_step(PolicyStep(step=1, layout_names=names, layout_sizes=sizes, observation=[0.0] * size))
        assert not published
        labels, sizes = node.layout
        node._on_step(PolicyStep(step=2, layout_names=labels, layout_sizes=sizes, observation=[0.1] * size))
        assert len(published) == 1 and list(published[0].names) == node.groups.names
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
