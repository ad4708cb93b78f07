"""`control_node`: the estimator and the policy node composed in one process.

They remain two nodes (/a1_estimator and /a1_policy, with their own parameters and topics, so a bag or
a tool sees the same graph), as a ROS 2 component container would hold them. One executor serves
both: a sample's feedback states reach the policy inside this process, without waking another one, and
the two nodes no longer compete for the cores with each other. `a1-stack run --compose` starts this
instead of two processes.
"""

from __future__ import annotations

import rclpy
from a1_sim import ros_io

from a1_policy.checkpoint import CheckpointError
from a1_policy.estimator_node import EstimatorNode
from a1_policy.policy_node import LayoutMismatchError, PolicyNode


def main(args: list[str] | None = None) -> None:
    import torch

    torch.set_num_threads(1)  # as in policy_node: one small MLP per control step
    rclpy.init(args=args)
    estimator = ros_io.create_or_exit("control_node", EstimatorNode)
    policy = ros_io.create_or_exit("control_node", PolicyNode, (CheckpointError, LayoutMismatchError))
    ros_io.spin_until_shutdown(estimator, policy)


if __name__ == "__main__":
    main()
