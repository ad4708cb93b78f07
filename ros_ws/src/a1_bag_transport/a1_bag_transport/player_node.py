"""`player_node` / `a1-play`: publish a bag's messages with their original timing, or scaled.

The serialized messages are published as recorded (no decode and re-encode); a topic whose type the bag
stored with another definition than the installed one is refused (its bytes would be misread). With --clock,
the bag's time is published on /clock at a steady wall-clock rate (unless the bag itself has /clock); topics
offered reliable or latched in the bag are replayed with that QoS.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import NoReturn

import rclpy
import yaml
from a1_bag.bagfile import BagError, definition_changed, read_messages
from a1_core.arg_types import non_negative_float, positive_float
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from a1_bag_transport.msgtypes import get_message

CLOCK_HZ = 40.0  # ros2 bag play --clock's rate when given no value
_ENUM = {"reliable": "1", "transient_local": "1"}  # older metadata writes the rmw enum values


def replay_qos(offers: list | str) -> QoSProfile:
    """The QoS to replay a topic with, from the publishers' offers the bag recorded (a list of profiles, or
    the YAML text of one, as older bags hold): reliable or latched only if every publisher offered it,
    as `ros2 bag play` decides."""
    profiles = yaml.safe_load(offers) if isinstance(offers, str) else offers
    profiles = [p for p in profiles or [] if isinstance(p, dict)]

    def every(key: str, value: str) -> bool:
        return bool(profiles) and all(str(p.get(key, "")).lower() in (value, _ENUM[value]) for p in profiles)

    reliable, latched = every("reliability", "reliable"), every("durability", "transient_local")
    return QoSProfile(
        depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def _refuse(text: str) -> NoReturn:
    """One line on stderr naming the problem and the fix, and exit code 2: nothing is played."""
    print(f"a1-play: {text}", flush=True, file=sys.stderr)
    raise SystemExit(2)


def main(args: list[str] | None = None) -> None:
    argv = sys.argv if args is None else args
    ros_args = argv[argv.index("--ros-args") :] if "--ros-args" in argv else []
    plain = argv[1 : argv.index("--ros-args")] if "--ros-args" in argv else argv[1:]
    parser = argparse.ArgumentParser(prog="a1-play", description="Replay a rosbag2 MCAP bag.")
    parser.add_argument("bag")
    parser.add_argument("-r", "--rate", type=positive_float, default=1.0, help="playback rate factor")
    parser.add_argument(
        "--clock",
        nargs="?",
        type=positive_float,
        const=CLOCK_HZ,
        default=None,
        metavar="HZ",
        help=f"publish the bag time on /clock HZ times per wall-clock second (default {CLOCK_HZ:g}, as ros2 bag play)",
    )
    parser.add_argument("--topics", nargs="*", help="only these topics")
    parser.add_argument("-l", "--loop", action="store_true", help="play the bag again and again until Ctrl-C")
    parser.add_argument(
        "--start-offset", type=non_negative_float, default=0.0, help="skip the first seconds of the bag"
    )
    parser.add_argument(
        "--remap", nargs="*", default=[], metavar="FROM:=TO", help="publish topic FROM as TO (as ros2 bag play)"
    )
    parser.add_argument(
        "--wait-subscribers",
        type=non_negative_float,
        default=1.0,
        help="seconds to let subscribers discover the publishers before playing",
    )
    opts = parser.parse_args(plain)  # a number out of its range is argparse's usage error, exit code 2
    remap = {}
    for rule in opts.remap:
        if ":=" not in rule:
            _refuse(f"--remap {rule!r} is not FROM:=TO")
        source, target = rule.split(":=", 1)
        remap[source] = target
    try:
        messages, report = read_messages(opts.bag, set(opts.topics) if opts.topics else None)
    except BagError as err:
        _refuse(str(err))
    for warning in report.warnings:
        print(f"a1-play: warning: {warning}", flush=True, file=sys.stderr)
    if messages:
        first = messages[0].log_time_ns + int(opts.start_offset * 1e9)
        messages = [m for m in messages if m.log_time_ns >= first]
    if not messages:
        _refuse(f"{opts.bag} has no messages to play (after --start-offset {opts.start_offset:g} s)")
    changed = _changed_definitions(messages)
    if changed:
        _refuse(
            f"{opts.bag} recorded {', '.join(changed)} with another definition of the type than the one installed; "
            "their bytes would be misread by every subscriber: leave them out with --topics, or replay with the "
            "message package the bag was recorded with"
        )
    qos_text = _offered_qos(opts.bag)
    rclpy.init(args=["a1-play", *ros_args])
    node = rclpy.create_node("a1_player")
    publishers = {}
    for m in messages:
        if m.topic not in publishers:
            publishers[m.topic] = node.create_publisher(
                get_message(m.type), remap.get(m.topic, m.topic), replay_qos(qos_text.get(m.topic, []))
            )
    clock_wanted = opts.clock is not None and "/clock" not in publishers
    clock_pub = node.create_publisher(Clock, "/clock", 10) if clock_wanted else None
    clock_period_s = 1.0 / opts.clock if clock_wanted else 0.0
    time.sleep(opts.wait_subscribers)
    published = 0
    try:
        while True:
            published += _play_once(messages, publishers, clock_pub, clock_period_s, opts.rate)
            if not opts.loop:
                break
        time.sleep(0.5)  # let the last reliable messages drain
        print(f"a1-play: published {published} messages", flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _play_once(messages, publishers, clock_pub, clock_period_s: float, rate: float) -> int:
    """The messages once, at their recorded spacing divided by `rate`. With a clock, /clock carries the bag
    time every `clock_period_s` of wall time in between (from the first message's time on), as ros2 bag play's
    --clock does, so a node on sim time sees time pass while the bag is quiet. Returns how many were published."""
    start_wall = time.monotonic()
    start_bag = messages[0].log_time_ns
    next_tick = start_wall

    def bag_time(wall: float) -> int:
        return start_bag + int((wall - start_wall) * rate * 1e9)

    for m in messages:
        due = start_wall + (m.log_time_ns - start_bag) / 1e9 / rate
        while clock_pub is not None and next_tick <= due:
            behind = time.monotonic() - next_tick
            if behind > clock_period_s:  # late (a slow machine): skip the ticks already past, never burst them
                next_tick += math.floor(behind / clock_period_s) * clock_period_s
                if next_tick > due:
                    break
            _sleep_until(next_tick)
            clock_pub.publish(Clock(clock=rclpy.time.Time(nanoseconds=bag_time(next_tick)).to_msg()))
            next_tick += clock_period_s
        _sleep_until(due)
        publishers[m.topic].publish(m.data)
    return len(messages)


def _sleep_until(wall: float) -> None:
    delay = wall - time.monotonic()
    if delay > 0:
        time.sleep(delay)


def _changed_definitions(messages) -> list[str]:
    """The topics whose stored type definition differs from the installed one (by each topic's first message)."""
    first: dict = {}
    for m in messages:
        first.setdefault(m.topic, m)
    try:
        return sorted(f"{topic} ({m.type})" for topic, m in first.items() if definition_changed(m))
    except BagError as err:
        _refuse(str(err))


def _offered_qos(bag: str) -> dict[str, list | str]:
    from pathlib import Path

    meta = Path(bag) / "metadata.yaml"
    if not meta.exists():
        return {}
    info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
    return {
        t["topic_metadata"]["name"]: t["topic_metadata"].get("offered_qos_profiles", "")
        for t in info.get("topics_with_message_count", [])
    }


if __name__ == "__main__":
    main()
