"""`recorder_node` / `a1-record`: record topics to a rosbag2 MCAP bag, as `ros2 bag record -s mcap`.

Messages are written serialized, as received, stamped with their receive time on the node's
clock (sim time under use_sim_time). SIGINT and SIGTERM finalise the bag; after SIGKILL the bag
keeps every chunk flushed so far (at most `flush_period` seconds are lost). With `stop_drain` > 0 a stop
first records on, for at most that long, while another node still publishes a recorded topic: `ros2 launch`
signals every node at once, and a node that works off its queue when stopped (the live saliency node)
would otherwise publish its last messages to a recorder already gone.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any, cast

import rclpy
from a1_bag.bagfile import BagWriteError, BagWriter, qos_profile
from a1_core.arg_types import non_negative_float, non_negative_int
from a1_ros import ros_io
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from a1_bag_transport.msgtypes import get_message
from a1_bag_transport.recorder_params import LATCHED, PARAMETERS, SENSOR, STACK_TYPES

TAKE_LAST_S = 0.2  # after the last publisher left: spinning on, to take what its readers already hold


class RecorderNode(Node):
    NAME = ros_io.NODE_NAMES["recorder"]

    def __init__(
        self, output: str | None = None, topics: list[str] | None = None, defaults: dict[str, Any] | None = None
    ) -> None:
        """`output`, `topics` and `defaults` (by parameter name) replace the parameters' defaults: the command
        line's values, which a parameter file or `-p` still overrides, as for every parameter."""
        super().__init__(self.NAME)
        given = {"output": output or None, "topics": list(topics) if topics else None, **(defaults or {})}
        specs = {
            name: replace(spec, default=given[name]) if given.get(name) is not None else spec
            for name, spec in PARAMETERS.items()
        }
        params = ros_io.declare_and_read(self, specs)
        out, wanted = params["output"], params["topics"]
        self.flush_period = float(params["flush_period"])
        self.stop_drain = float(params["stop_drain"])
        if not out:
            raise ValueError("parameter 'output' is empty: give the bag folder to write")
        flush_messages = int(params["flush_messages"])
        # chunks reach the disk every flush_period seconds of wall *or* sim time (lockstep runs faster than
        # real time), or every flush_messages messages: a SIGKILL loses at most about that much
        try:
            self.writer = BagWriter(
                out,
                flush_period=self.flush_period,
                flush_messages=flush_messages,
                max_bag_duration=float(params["max_bag_duration"]),
                max_bag_size=int(params["max_bag_size"]),
            )
        except OSError as err:  # the folder cannot be made: a file in the way, no permission, no space
            raise ValueError(f"cannot create the bag {out}: {err.strerror or err}") from None
        # names as the node resolves them: the stack's relative names land in this node's namespace
        self.wanted = [self.resolve_topic_name(t) for t in wanted if t]
        self.stack_types = {self.resolve_topic_name(t): v for t, v in STACK_TYPES.items()}
        self.sensor = {self.resolve_topic_name(t) for t in SENSOR}
        self.latched = {self.resolve_topic_name(t) for t in LATCHED}
        self.subscribed: set[str] = set()
        self.create_timer(0.1, self._discover, clock=Clock(clock_type=ClockType.STEADY_TIME))  # not sim time
        self._discover()
        self.get_logger().info(f"recording {len(self.wanted)} topics to {out}")

    def _qos_for(self, topic: str) -> QoSProfile:
        """Match what the publishers offer, as ros2 bag does: reliable only if all are."""
        infos = self.get_publishers_info_by_topic(topic)
        if not infos and topic in self.stack_types:  # not discovered yet: what the stack will offer
            sensor, latched = topic in self.sensor, topic in self.latched
            return QoSProfile(
                depth=1000,
                reliability=ReliabilityPolicy.BEST_EFFORT if sensor else ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )
        reliable = bool(infos) and all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        latched = bool(infos) and all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return QoSProfile(
            depth=1000,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )

    def _discover(self) -> None:
        types = {**self.stack_types, **dict(self.get_topic_names_and_types())}
        for topic in self.wanted:
            if topic in self.subscribed or topic not in types:
                continue
            type_name = types[topic][0]
            qos = self._qos_for(topic)
            self.writer.add_topic(topic, type_name)
            callback = cast(Callable[[bytes], None], lambda data, t=topic: self._on_message(t, data))
            self.create_subscription(get_message(type_name), topic, callback, qos, raw=True)
            self.subscribed.add(topic)
        for topic in self.subscribed:  # offers seen so far, so a topic that never sends still lists them
            if not self.writer.has_channel(topic):
                self._take_offers(topic)

    def _take_offers(self, topic: str) -> None:
        """The publishers' offers and type hash as discovery tells them (fixed once the topic has a message)."""
        infos = self.get_publishers_info_by_topic(topic)
        if infos:
            hashes = [str(i.topic_type_hash) for i in infos if str(i.topic_type_hash).startswith("RIHS01_")]
            self.writer.update_topic(topic, offered_profiles(infos), hashes[0] if hashes else None)

    def _on_message(self, topic: str, data: bytes) -> None:
        if not self.writer.has_channel(topic):  # the first message: its publishers are known by now
            self._take_offers(topic)
        self.writer.write(topic, data, self.get_clock().now().nanoseconds)

    def publishing_peers(self) -> list[str]:
        """The other nodes that still publish a topic this node records (by their full names)."""
        own = (self.get_name(), self.get_namespace())
        peers = {
            f"{info.node_namespace.rstrip('/')}/{info.node_name}"
            for topic in self.subscribed
            for info in self.get_publishers_info_by_topic(topic)
            if (info.node_name, info.node_namespace) != own
        }
        return sorted(peers)

    def close(self) -> None:
        """Finalise the bag; after a refused write there is nothing more to write (the failure was logged)."""
        self.writer.close()
        if not self.writer.failed:
            self.get_logger().info(f"bag closed: {self.writer.message_count} messages in {self.writer.path}")


def offered_profiles(infos) -> list[dict]:
    """Each publisher's offered QoS as a complete rosbag2 profile (what `ros2 bag record` stores)."""
    return [profile_of(info.qos_profile) for info in infos]


def profile_of(qos: QoSProfile) -> dict:
    """One QoS profile in rosbag2's words: each policy by its rmw name, so what discovery cannot tell (a remote
    publisher's history and depth) is written as rosbag2 writes it, `unknown` and 0, not guessed."""

    def duration(d) -> dict:
        sec, nsec = divmod(int(d.nanoseconds), 10**9)
        return {"sec": sec, "nsec": nsec}

    profile = qos_profile(
        qos.reliability == ReliabilityPolicy.RELIABLE,
        qos.durability == DurabilityPolicy.TRANSIENT_LOCAL,
        qos.depth,
        durations={
            "deadline": duration(qos.deadline),
            "lifespan": duration(qos.lifespan),
            "liveliness_lease_duration": duration(qos.liveliness_lease_duration),
        },
    )
    profile.update(
        history=qos.history.name.lower(),
        reliability=qos.reliability.name.lower(),
        durability=qos.durability.name.lower(),
        liveliness=qos.liveliness.name.lower(),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions),
    )
    return profile


def main(args: list[str] | None = None) -> None:
    argv = sys.argv if args is None else args
    ros_args = argv[argv.index("--ros-args") :] if "--ros-args" in argv else []
    plain = argv[1 : argv.index("--ros-args")] if "--ros-args" in argv else argv[1:]
    parser = argparse.ArgumentParser(prog="a1-record", description="Record topics to a rosbag2 MCAP bag.")
    parser.add_argument(
        "-o", "--output", help="bag folder to create (default: rosbag2_YYYY_MM_DD-HH_MM_SS here, as ros2 bag names it)"
    )
    parser.add_argument(
        "-d",
        "--max-bag-duration",
        type=non_negative_float,
        metavar="SECONDS",
        help="split the bag into files of this many seconds of log time, as ros2 bag record -d (default: one file)",
    )
    parser.add_argument(
        "-b",
        "--max-bag-size",
        type=non_negative_int,
        metavar="BYTES",
        help="split the bag into files of about this many bytes, as ros2 bag record -b (default: one file)",
    )
    parser.add_argument("topics", nargs="*", help="topics (default: the whole A1 stack)")
    opts = parser.parse_args(plain)
    splits = {"max_bag_duration": opts.max_bag_duration, "max_bag_size": opts.max_bag_size}
    if opts.output is None and not any("output:=" in a for a in ros_args):
        opts.output = time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S")
    rclpy.init(args=["a1-record", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    # a bad setting (a parameter out of its range, a folder that cannot be made): one line, exit 2
    node = ros_io.create_or_exit(RecorderNode.NAME, lambda: RecorderNode(opts.output, opts.topics or None, splits))

    stopping: list[int] = []  # the stop signals received; the handler only notes them, so none lands in a callback

    def stop(signum, frame):  # finish the bag on SIGTERM as on Ctrl-C; a second signal ends the drain
        stopping.append(signum)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)  # also when started with SIGINT ignored (background jobs)
    # one executor for the whole run: rclpy.spin_once(node) would add and remove the node (and rebuild
    # its wait set) for every single message, which caps a Python recorder far below 500 Hz x 7 topics
    executor = ros_io.make_executor()
    executor.add_node(node)
    status = 0
    try:
        while rclpy.ok() and not stopping:
            executor.spin_once(timeout_sec=0.1)  # returns often, so signals are handled promptly
        if stopping and node.stop_drain > 0:
            drain(node, executor, stopping)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except BagWriteError as err:  # the disk is full or refuses: stop recording, keep what is on disk
        node.get_logger().fatal(str(err))
        ros_io.linger_for_rosout(node)
        status = 1
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):  # closing writes the bag's summary: nothing may cut it short
            signal.signal(sig, signal.SIG_IGN)
        try:
            node.close()
        except BagWriteError as err:  # the closing summary itself was refused
            node.get_logger().fatal(str(err))
            ros_io.linger_for_rosout(node)
            status = 1
        node.destroy_node()
        rclpy.try_shutdown()
    if status:
        raise SystemExit(status)


def drain(node: RecorderNode, executor, stopping: list[int]) -> None:
    """After a stop: record on while other nodes publish a recorded topic, for at most `stop_drain` seconds or
    until a second stop signal. A publisher that has left may have had its last messages acknowledged by this
    node's readers but not yet taken: they are taken before the bag closes."""
    started = time.monotonic()
    deadline = started + node.stop_drain
    peers = node.publishing_peers()
    while peers and rclpy.ok() and time.monotonic() < deadline and len(stopping) < 2:
        executor.spin_once(timeout_sec=0.05)
        peers = node.publishing_peers()
    waited = time.monotonic() - started
    taken_until = time.monotonic() + TAKE_LAST_S
    while rclpy.ok() and time.monotonic() < taken_until and len(stopping) < 2:
        executor.spin_once(timeout_sec=0.01)
    if peers:
        node.get_logger().warning(
            f"stopping: {', '.join(peers)} still publish after {node.stop_drain:g} s (stop_drain); closing the bag"
        )
    else:
        node.get_logger().info(f"stopping: recorded on {waited:.2f} s, until no other node published")


if __name__ == "__main__":
    main()
