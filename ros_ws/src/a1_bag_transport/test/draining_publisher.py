"""A node that, like the live saliency node, goes on publishing for a while after its stop signal (it works off
a queue): numbered JointTargets on a1/joint_targets, then the count it published, on stdout, once all are
acknowledged. For tests/test_recorder_stop_drain.py."""

from __future__ import annotations

import signal
import sys
import time

import rclpy
from a1_msgs.msg import JointTargets
from a1_ros import ros_io
from rclpy.duration import Duration
from rclpy.signals import SignalHandlerOptions


def main() -> None:
    after_stop_s = float(sys.argv[1])
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("draining_publisher")
    pub = node.create_publisher(JointTargets, ros_io.TOPICS["joint_targets"], ros_io.COMMAND_QOS)
    stopped: list[float] = []
    signal.signal(signal.SIGINT, lambda *_: stopped.append(time.monotonic()))
    while pub.get_subscription_count() < 1 and not stopped:
        time.sleep(0.01)
    print("matched", flush=True)
    count = 0
    while not stopped or time.monotonic() - stopped[0] < after_stop_s:
        pub.publish(JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=count))
        count += 1
        time.sleep(0.02)
    acked = pub.wait_for_all_acked(Duration(seconds=5.0))
    print(f"published {count} acked {acked}", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
