"""A late joiner, as `ros2 topic echo` would be: subscribes to the given topics of a running graph with a
deep history and the durability and reliability the publishers offer (as ros2 topic echo adapts), listens
for a while and prints, per topic, how many of the messages it got were already old when it joined
(stamped more than `--old` seconds before the sim time at their arrival)."""

from __future__ import annotations

import argparse
import json
import time

import rclpy
from a1_msgs.msg import FeedbackState, FeedbackStates, JointTargets, PolicyStep
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock

TYPES = {
    "feedback": FeedbackState,
    "feedback_states": FeedbackStates,
    "policy_step": PolicyStep,
    "joint_targets": JointTargets,
}


def adapted_qos(node, topic: str) -> QoSProfile:
    """The deepest request that matches every publisher of `topic` (waits up to 5 s for them)."""
    deadline = time.monotonic() + 5.0
    infos = node.get_publishers_info_by_topic(topic)
    while not infos and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
        infos = node.get_publishers_info_by_topic(topic)
    if not infos:
        raise SystemExit(f"late_subscriber: no publisher of {topic}")
    latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    return QoSProfile(
        depth=1000,
        history=HistoryPolicy.KEEP_LAST,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--topic", action="append", nargs=2, metavar=("KIND", "NAME"), required=True)
    parser.add_argument("--listen", type=float, default=2.0)
    parser.add_argument("--old", type=float, default=0.3)
    args = parser.parse_args()
    arrivals: dict[str, list[tuple[float, float]]] = {name: [] for _, name in args.topic}
    clock: list[tuple[float, float]] = []  # (wall time at arrival, sim time)
    rclpy.init()
    try:
        node = rclpy.create_node("late_subscriber")

        def stamp_of(msg) -> float:
            return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec

        node.create_subscription(  # best effort matches any publisher of /clock
            Clock,
            "/clock",
            lambda m: clock.append((time.monotonic(), m.clock.sec + 1e-9 * m.clock.nanosec)),
            qos_profile_sensor_data,
        )
        for kind, name in args.topic:
            qos = adapted_qos(node, name)
            node.create_subscription(
                TYPES[kind], name, lambda m, n=name: arrivals[n].append((time.monotonic(), stamp_of(m))), qos
            )
        end = time.monotonic() + args.listen
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        node.destroy_node()
    finally:
        rclpy.shutdown()
    if not clock:
        raise SystemExit("late_subscriber: no /clock received; is the graph running?")
    result = {}
    for name, items in arrivals.items():
        old = 0
        for wall, stamp in items:
            nearest_wall, sim = min(clock, key=lambda c: abs(c[0] - wall))
            if sim + (wall - nearest_wall) - stamp > args.old:  # realtime: sim time runs at wall rate
                old += 1
        result[name] = {"received": len(items), "old": old}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
