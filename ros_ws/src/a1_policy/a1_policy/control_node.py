"""`control_node`: the estimator and the policy node composed in one process.

They remain two nodes (/a1_estimator and /a1_policy, with their own parameters and topics, so a bag or
a tool sees the same graph), as a ROS 2 component container would hold them. One executor serves
both, and the two nodes no longer compete for the cores with each other. The feedback states reach the
policy in-process, as intra-process communication would deliver them: the estimator hands the values
the messages carry to the policy node before publishing them (/a1/feedback_states, /a1/feedback/*) for
everyone else (the recorder, tools), so the policy answers a sample without a DDS round trip. `a1-stack run --compose`
starts this instead of two processes.
"""

from __future__ import annotations

import rclpy
from a1_core.checkpoint import CheckpointError
from a1_core.estimator import settings_mismatch
from a1_ros import ros_io

from a1_policy.estimator_node import EstimatorNode
from a1_policy.policy_node import LayoutMismatchError, PolicyNode


def main(args: list[str] | None = None) -> None:
    import torch

    torch.set_num_threads(1)  # as in policy_node: one small MLP per control step
    rclpy.init(args=args)
    estimator = ros_io.create_or_exit(EstimatorNode.NAME, EstimatorNode)
    policy = ros_io.create_or_exit(
        PolicyNode.NAME, lambda: PolicyNode(subscribe_feedback=False), (CheckpointError, LayoutMismatchError)
    )
    problem = settings_mismatch(policy.controller.metadata.estimator, estimator.config.to_dict())
    if problem is not None:  # composed: the estimator is in this process, so check it directly
        policy.get_logger().fatal(f"the estimator does not make the inputs the policy was trained on: {problem}")
        rclpy.try_shutdown()
        raise SystemExit(2)
    estimator.connect_local(policy.on_sample, policy.local_inputs)
    ros_io.spin_until_shutdown(estimator, policy)


if __name__ == "__main__":
    main()
