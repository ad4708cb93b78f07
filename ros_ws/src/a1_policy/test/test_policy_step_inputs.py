"""The policy node takes or refuses a control step's inputs as one message: a step is never assembled from the
good states of two bad messages, and a re-sent sample is answered once, identically. In-process (one node, no
DDS peers): the node's publishers are replaced by lists."""

from __future__ import annotations

import numpy as np
from a1_core.layouts import Layout
from a1_core.testing import wobbly_policy
from a1_ros.wire import FeedbackBundleEncoder, FeedbackSample

TWO_STATES = Layout(("gravity_vector", "base_linear_velocity"), False)


class Recorder:
    def __init__(self) -> None:
        self.messages: list = []

    def publish(self, msg) -> None:
        self.messages.append(msg)


def test_a_step_is_taken_or_refused_as_one_message(tmp_path):
    import rclpy
    from a1_policy.policy_node import PolicyNode

    policy = wobbly_policy(tmp_path / "policy", TWO_STATES)
    rclpy.init(args=["--ros-args", "-p", f"policy:={policy}", "-p", "check_estimator:=false"])
    try:
        node = PolicyNode()
        targets, steps = Recorder(), Recorder()
        node.pub_targets, node.pub_step = targets, steps  # type: ignore[assignment]
        encoder = FeedbackBundleEncoder("base_link")
        now = node.get_clock().now().nanoseconds

        def bundle(stamp: int, step: int, gravity, velocity) -> bytes:
            states = [("gravity_vector", gravity), ("base_linear_velocity", velocity), ("phase", [0.0, 1.0])]
            samples = [FeedbackSample(stamp, name, step, np.asarray(v, dtype=np.float64)) for name, v in states]
            return encoder.pack(stamp, step, samples)

        upright, still = [0.0, 0.0, -1.0], [0.0, 0.0, 0.0]
        node.on_states(bundle(now, 7, upright, [1e30, 0.0, 0.0]))  # good gravity, absurd velocity
        node.on_states(bundle(now + 1, 7, [float("nan"), 0.0, -1.0], still))  # the other way round, same step
        assert not steps.messages and node.holding  # neither message, nor the two together, made a command
        good = bundle(now + 2, 7, upright, still)
        node.on_states(good)
        assert [m for m in targets.messages if isinstance(m, bytes)] and len(steps.messages) == 1
        answered = targets.messages[-1]
        node.on_states(good)  # the lockstep simulator re-sends a sample it got no answer to
        assert targets.messages[-1] == answered and len(targets.messages) == 2 and len(steps.messages) == 1
        node.on_states(bundle(now + 3, 8, upright, still))
        assert len(steps.messages) == 2 and not node.holding
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
