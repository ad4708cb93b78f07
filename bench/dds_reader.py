"""bench.dds's reader process: answers once all N feedback topics carried a stamp (`python -m bench.dds_reader N`)."""

from __future__ import annotations

import contextlib
import functools
import sys
from collections.abc import Callable

import numpy as np
import rclpy
from a1_msgs.msg import FeedbackState, JointTargets
from a1_ros import ros_io
from a1_ros.wire import PolicyOutputEncoders


def main() -> None:
    count = int(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("bench_dds_reader")
    answer = node.create_publisher(JointTargets, "bench/answer", ros_io.COMMAND_QOS)
    encoder = PolicyOutputEncoders(["joint_position"], [12])
    seen: dict[int, set[int]] = {}

    def on_state(data: bytes, index: int) -> None:
        stamp = ros_io.header_stamp_ns(data)
        got = seen.setdefault(stamp, set())
        got.add(index)
        if len(got) == count:
            del seen[stamp]
            answer.publish(encoder.targets(stamp, 0, np.zeros(12)))

    for i in range(count):
        callback: Callable[[bytes], None] = functools.partial(on_state, index=i)
        node.create_subscription(FeedbackState, f"bench/state_{i}", callback, ros_io.STATE_QOS, raw=True)
    executor = ros_io.make_executor(node.context)
    executor.add_node(node)
    with contextlib.suppress(KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        executor.spin()


if __name__ == "__main__":
    main()
