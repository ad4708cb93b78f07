"""ROS-side helpers shared by the nodes: QoS profiles, message builders, parameter plumbing.

Only node modules import this (it imports rclpy); the cores stay importable without ROS.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
from a1_core import convention as cv
from a1_core.rotations import quat_to_matrix
from a1_core.sensors import GroundTruth, RawSensors
from a1_core.topics import (  # noqa: F401 - re-exported
    LATCHED_TOPICS,
    NODE_NAMES,
    SENSOR_TOPICS,
    TOPIC_TYPES,
    TOPICS,
    feedback_topic,
)
from a1_msgs.msg import FootContacts, GroundTruthFeet, JointTargets, PolicyStep
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import Imu, JointState

from a1_ros.node_params import as_param

NodeT = TypeVar("NodeT", bound=Node)

NS = 1_000_000_000
WORLD_FRAME = "odom"  # REP 105; in simulation the odometry source is the truth, so odom is the world frame
BASE_FRAME = "base_link"  # REP 105 (the URDF root link trunk, see robot_frames)

SENSOR_QOS = qos_profile_sensor_data  # best effort, shallow: a late sample is worth less than a new one
SENSOR_INPUT_QOS = QoSProfile(  # best effort, but deep enough for a 500 Hz burst in lockstep
    depth=50,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    history=HistoryPolicy.KEEP_LAST,
)
COMMAND_QOS = QoSProfile(  # reliable; a late joiner gets the latest commands; a slow reader (a recorder) keeps up
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
# /a1/feedback_states, what the policy reads: reliable, and only the latest sample kept for late joiners (a late
# `ros2 topic echo` prints one sample, never a backlog; one sample is in flight per control period). Best effort
# costs a quarter per message (18 vs 74 us to one reader, measured here) but lost the first samples to a policy
# that matched late, which cost lockstep a 0.2 s re-send each time (six in a one-second 500 Hz test).
STATE_QOS = QoSProfile(
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
SAMPLES_QOS = QoSProfile(  # the sample batches: every one is needed; in realtime one per 2 ms sample, so 50 hold
    history=HistoryPolicy.KEEP_LAST,
    depth=50,
    reliability=ReliabilityPolicy.RELIABLE,  # 100 ms of a reader's stall
)
# policy steps and live saliency stream to recorders and plots: reliable with a deep history, so a slow
# recorder keeps up, but volatile, so a late joiner gets nothing old (the stack starts the simulation only
# once its recorder has matched, so a bag still begins at step 0)
STREAM_QOS = QoSProfile(
    depth=500,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
    history=HistoryPolicy.KEEP_LAST,
)


# /a1/feedback/<state>, for recorders and plots: streamed (volatile), and written only while subscribed, so a
# late joiner never gets a sample kept from before it joined
PER_STATE_QOS = STREAM_QOS

TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)  # as tf2's broadcasters offer
LATCHED_QOS = QoSProfile(  # /tf_static and /robot_description: one message, for every late joiner
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)


def tf_message(ns: int, transforms) -> Any:
    """tf2_msgs/TFMessage of `robot_frames.FrameTransform`s, all stamped `ns`: the oracle that
    wire.TransformsEncoder, which the simulator publishes /tf and /tf_static with, is tested against."""
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    stamp = to_time(ns)
    out = []
    for t in transforms:
        msg = TransformStamped()
        msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, t.parent, t.child
        msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = (
            float(v) for v in t.translation
        )
        r = msg.transform.rotation
        r.x, r.y, r.z, r.w = (float(v) for v in t.rotation)
        out.append(msg)
    return TFMessage(transforms=out)


def to_time(ns: int) -> Time:
    return Time(sec=int(ns // NS), nanosec=int(ns % NS))


def header_stamp_ns(data: bytes) -> int:
    """The std_msgs/Header stamp that opens a CDR-serialised message (after the 4-byte encapsulation):
    raw subscribers read it without decoding the message."""
    sec, nanosec = struct.unpack_from("<iI" if data[1] else ">iI", data, 4)
    return sec * NS + nanosec


def joint_state_msg(ns: int, raw: RawSensors) -> JointState:
    msg = JointState()
    msg.header.stamp = to_time(ns)
    msg.header.frame_id = BASE_FRAME
    msg.name = list(cv.JOINT_STATE_NAMES)  # the URDF's names and signs (a1_core.convention)
    msg.position = (cv.SIGN * raw.joint_position).tolist()
    msg.velocity = (cv.SIGN * raw.joint_velocity).tolist()
    msg.effort = (cv.SIGN * raw.joint_torque).tolist()
    return msg


def imu_msg(ns: int, raw: RawSensors) -> Imu:
    msg = Imu()
    msg.header.stamp = to_time(ns)
    msg.header.frame_id = BASE_FRAME
    x, y, z, w = raw.imu_orientation.tolist()
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = x, y, z, w
    msg.angular_velocity = Vector3(
        x=float(raw.imu_angular_velocity[0]), y=float(raw.imu_angular_velocity[1]), z=float(raw.imu_angular_velocity[2])
    )
    a = raw.imu_linear_acceleration
    msg.linear_acceleration = Vector3(x=float(a[0]), y=float(a[1]), z=float(a[2]))
    return msg


def foot_contacts_msg(ns: int, raw: RawSensors, contact: np.ndarray) -> FootContacts:
    msg = FootContacts()
    msg.header.stamp = to_time(ns)
    msg.header.frame_id = WORLD_FRAME
    msg.leg_names = list(cv.LEG_NAMES)
    msg.force = [Vector3(x=float(f[0]), y=float(f[1]), z=float(f[2])) for f in raw.foot_forces]
    msg.contact = [float(c) for c in contact]
    return msg


def base_twist(
    orientation: np.ndarray, linear_world: np.ndarray, angular_world: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """World-frame base velocities rotated into the base frame, as Odometry's twist carries them."""
    rot_t = quat_to_matrix(orientation).T
    return rot_t @ np.asarray(linear_world), rot_t @ np.asarray(angular_world)


def odometry_msg(
    ns: int, position: np.ndarray, orientation: np.ndarray, linear_world: np.ndarray, angular_world: np.ndarray
) -> Odometry:
    """nav_msgs/Odometry per REP 105: pose in `world`, twist in the `base` (child) frame."""
    msg = Odometry()
    msg.header.stamp = to_time(ns)
    msg.header.frame_id = WORLD_FRAME
    msg.child_frame_id = BASE_FRAME
    p = msg.pose.pose.position
    p.x, p.y, p.z = (float(v) for v in position)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in orientation)
    lin, ang = base_twist(orientation, linear_world, angular_world)
    msg.twist.twist.linear = Vector3(x=float(lin[0]), y=float(lin[1]), z=float(lin[2]))
    msg.twist.twist.angular = Vector3(x=float(ang[0]), y=float(ang[1]), z=float(ang[2]))
    return msg


def ground_truth_feet_msg(ns: int, truth: GroundTruth) -> GroundTruthFeet:
    """The oracle that wire.SensorEncoders.ground_truth_feet, which the simulator publishes with, is tested against."""
    msg = GroundTruthFeet()
    msg.header.stamp = to_time(ns)
    msg.header.frame_id = WORLD_FRAME
    msg.leg_names = list(cv.LEG_NAMES)
    msg.position = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in truth.foot_positions]
    msg.in_contact = [bool(c) for c in truth.foot_contacts]
    msg.body_ground_contact = bool(truth.body_ground_contact)
    msg.contact_links = list(truth.contact_links)
    return msg


# ---------------------------------------------------------------------------- running nodes
def joint_targets_msg(ns: int, step: int, q: np.ndarray, safe_hold: bool) -> JointTargets:
    """Targets for control step `step`, clamped to the joint limits: the oracle that wire.PolicyOutputEncoders,
    which the policy node publishes with, is tested against."""
    msg = JointTargets(
        joint_names=list(cv.JOINT_NAMES), position=cv.clamp_to_limits(q).tolist(), step=step, safe_hold=safe_hold
    )
    msg.header.stamp = to_time(ns)
    return msg


def policy_step_msg(
    ns: int, step: int, labels: list[str], sizes: list[int], obs, network_output, action, joint_targets
) -> PolicyStep:
    msg = PolicyStep(
        step=step,
        layout_names=list(labels),
        layout_sizes=list(sizes),
        observation=np.asarray(obs, dtype=np.float64).tolist(),
        network_output=np.asarray(network_output, dtype=np.float64).tolist(),
        action=np.asarray(action, dtype=np.float64).tolist(),
        joint_targets=np.asarray(joint_targets, dtype=np.float64).tolist(),
        safe_hold=False,
    )
    msg.header.stamp = to_time(ns)
    return msg


def create_or_exit(
    node_name: str, factory: Callable[[], NodeT], errors: tuple[type[BaseException], ...] = (ValueError,)
) -> NodeT:
    """Build a node after rclpy.init; a bad setting ends the process with one line through the node's logger
    (the console, the ROS log file and /rosout) and exit code 2."""
    import rclpy
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

    caught: tuple[type[BaseException], ...] = (*errors, InvalidParameterValueException, InvalidParameterTypeException)
    try:
        return factory()
    except caught as err:
        log_fatal(node_name, str(err))
        rclpy.try_shutdown()
        raise SystemExit(2) from None


# how long a refused node waits for a /rosout reader to match before it exits: a process that fails at once has a
# participant still announcing itself; here its first match took 0.03-1.5 s with a training run on both cores, and
# at 2 s a reader missed the line in 2 of 20 tries (none in 50 at 4 s)
ROSOUT_LINGER_S = 4.0


def log_fatal(node_name: str, text: str) -> None:
    """One fatal line from a node that could not be built, through a stand-in node of its name: rcl puts a line
    on /rosout only for a live node's logger. /rosout is transient local, so a reader that matches while the
    stand-in lives gets the line; it waits up to ROSOUT_LINGER_S for one."""
    import rclpy

    # the refused node may still exist (it failed after rcl made it): its name's /rosout publisher then carries
    # the line, and rcl's warning that the name is registered twice would be noise
    rclpy.logging.set_logger_level("rcl.logging_rosout", rclpy.logging.LoggingSeverity.ERROR)
    try:
        reporter = rclpy.create_node(node_name)
    except Exception:  # noqa: BLE001 - a name rcl refuses: the console and the log file still get the line
        rclpy.logging.get_logger(node_name).fatal(text)
        return
    reporter.get_logger().fatal(text)
    linger_for_rosout(reporter)
    reporter.destroy_node()


def full_node_name(node: Node, name: str) -> str:
    """`name` as a fully qualified node name: as given when absolute, else in `node`'s namespace (where the
    stack's nodes run side by side)."""
    if not name.strip("/"):
        raise ValueError(f"a peer's node name is {name!r}; give the node's name (recorder_node, saliency_node)")
    if name.startswith("/"):
        return name
    return f"{node.get_namespace().rstrip('/')}/{name}"


def _full_names(infos: Any) -> set[str]:
    return {f"{info.node_namespace.rstrip('/')}/{info.node_name}" for info in infos}


def subscriber_names(node: Node, topic: str) -> set[str]:
    """The fully qualified names of the nodes subscribed to `topic` (resolved and remapped as `node` would): a wait
    for a peer matches its name, not a count that any `ros2 topic echo` adds to."""
    return _full_names(node.get_subscriptions_info_by_topic(topic))


def publisher_names(node: Node, topic: str) -> set[str]:
    """The fully qualified names of the nodes publishing `topic` (as `subscriber_names`)."""
    return _full_names(node.get_publishers_info_by_topic(topic))


def peers_not_taking(node: Node, publisher: Any, topic: str, peers: list[str]) -> list[str]:
    """Which of `peers` (full node names) do not yet take what `publisher` sends on `topic` (its unresolved name):
    a peer takes it once the graph lists it among the topic's subscribers of the publisher's type whose QoS can
    match the publisher's, and the publisher has matched as many subscriptions as the graph lists such (the graph
    learns of a reader a moment before or after the publisher matches it). A reader whose type or QoS can never
    match is not waited for. Both profiles compared are the graph's: rclpy's check misreads the graph's Infinite
    deadline and lease of a subscription against a publisher's own unset ones as a mismatch."""
    from rclpy.qos import QoSCompatibility, qos_check_compatible

    own = node.get_fully_qualified_name()
    offered = [info for info in node.get_publishers_info_by_topic(topic) if _full_names([info]) == {own}]
    if not offered:
        return list(peers)  # the graph does not list this publisher yet
    compatible = [
        info
        for info in node.get_subscriptions_info_by_topic(topic)
        if info.topic_type == offered[0].topic_type
        and qos_check_compatible(offered[0].qos_profile, info.qos_profile)[0] != QoSCompatibility.ERROR
    ]
    names = _full_names(compatible)
    missing = [peer for peer in peers if peer not in names]
    if not missing and publisher.get_subscription_count() < len(compatible):
        return list(peers)  # all listed, not all matched yet
    return missing


def linger_for_rosout(node: Node) -> None:
    """Keep a node that has just logged its last line alive until a /rosout reader has matched (at most
    ROSOUT_LINGER_S), and a little longer, so the line reaches it (/rosout keeps its history for late joiners
    only while the node lives). Not an acknowledgement: rcl does not expose the rosout publisher."""
    import time

    deadline = time.monotonic() + ROSOUT_LINGER_S
    while time.monotonic() < deadline and node.count_subscribers("/rosout") == 0:
        time.sleep(0.01)
    if node.count_subscribers("/rosout"):
        time.sleep(0.5)  # matched: the history reaches it on the next heartbeat (0.2 s lost it under load)


LEAN_EXECUTOR_RCLPY = ("7.1.",)  # the rclpy releases (Jazzy) whose private wait-set API LeanExecutor was tested on


def rclpy_version() -> str | None:
    """rclpy's version: from pip's metadata (the PyPI wheels) or its package.xml (an apt or source install)."""
    import importlib.metadata
    import xml.etree.ElementTree as ET

    try:
        return importlib.metadata.version("rclpy")
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        from ament_index_python.packages import get_package_share_directory

        version = ET.parse(os.path.join(get_package_share_directory("rclpy"), "package.xml")).find("version")
        return version.text if version is not None else None
    except (ImportError, LookupError, OSError, ET.ParseError):
        return None


EXECUTORS = ("lean", "rclpy", "events")  # A1_EXECUTOR's choices (make_executor)


def make_executor(context: Any = None, events_allowed: bool = True) -> Any:
    """The stack's executor: LeanExecutor, or rclpy's SingleThreadedExecutor when A1_EXECUTOR=rclpy or when
    the installed rclpy is not a release LeanExecutor was tested on (it uses rclpy's private wait-set API).
    A1_EXECUTOR=events gives rclpy.experimental.EventsExecutor, with a warning, for the benchmark that measures
    it (the lockstep graph has not run on it: bench/RESULTS.md); `events_allowed=False` (the launcher's own
    monitor) keeps LeanExecutor then, so that only the nodes are measured."""
    choice = os.environ.get("A1_EXECUTOR", "lean")
    if choice not in EXECUTORS:
        raise SystemExit(f"A1_EXECUTOR={choice!r} is not an executor: use lean (the default) or rclpy")
    if choice == "events" and not events_allowed:
        choice = "lean"
    if choice == "events":
        import rclpy.logging
        from rclpy.experimental import EventsExecutor

        rclpy.logging.get_logger("a1_executor").warning(
            "A1_EXECUTOR=events: rclpy's experimental EventsExecutor, offered to benchmark it; the lockstep graph "
            "has not run on it (bench/RESULTS.md)"
        )
        return EventsExecutor(context=context)
    version = rclpy_version() if choice == "lean" else None
    if choice == "lean" and not (version and version.startswith(LEAN_EXECUTOR_RCLPY)):
        import rclpy.logging

        rclpy.logging.get_logger("a1_executor").warning(
            f"LeanExecutor is tested on rclpy {', '.join(v + 'x' for v in LEAN_EXECUTOR_RCLPY)} and this is rclpy "
            f"{version or 'of unknown version'}: running on rclpy's SingleThreadedExecutor (A1_EXECUTOR=rclpy "
            "silences this)"
        )
        choice = "rclpy"
    if choice == "rclpy":
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor(context=context)
    from a1_ros.lean_executor import LeanExecutor

    return LeanExecutor(context)


def freeze_startup_objects() -> None:
    """Move everything allocated so far (imported modules, torch, messages' type support) out of the
    garbage collector's reach, so a collection in the control loop only scans what the loop allocates:
    a full collection over the startup objects takes milliseconds, which lands in the tail latency.
    A1_GC_FREEZE=0 leaves the collector as it is."""
    import gc

    if os.environ.get("A1_GC_FREEZE", "1") != "0":
        gc.collect()
        gc.freeze()


def spin_until_shutdown(*nodes: Node) -> None:
    """Spin the nodes on one executor until Ctrl-C or shutdown, then destroy them and shut rclpy down."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    executor = make_executor(nodes[0].context)
    for node in nodes:
        executor.add_node(node)
    freeze_startup_objects()
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()


# ---------------------------------------------------------------------------- parameters
def unflatten(values: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in values.items():
        parts = key.split(".")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return out


def declare_and_read(node: Node, defaults: dict[str, Any], prefix: str = "", owner: str = "read at start") -> dict:
    """Declare each entry (a node_params.Param, or a plain default: read-only, described by `owner`) as
    parameter `prefix + name` with its descriptor, and return the values in effect."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    values = {}
    for name, entry in defaults.items():
        spec = as_param(prefix + name, entry, owner)
        default = spec.default
        descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only)
        if spec.low is not None and spec.high is not None:
            if isinstance(default, bool) or not isinstance(default, int | float):
                raise TypeError(f"parameter {prefix + name}: a range needs a number")
            if isinstance(default, int):
                descriptor.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=0)]
            else:
                descriptor.floating_point_range = [
                    FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high), step=0.0)
                ]
        value = node.declare_parameter(prefix + name, default, descriptor).value
        if isinstance(default, float) and isinstance(value, int):
            value = float(value)
        values[name] = list(value) if isinstance(value, tuple | list) else value
    return values
