"""Message <-> core-record conversions, duck-typed so they serve rclpy and rosbags messages alike.

No ROS imports: the offline tools feed rosbags-deserialised messages through the same functions
the nodes use, which keeps one definition of every field's meaning.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np

from a1_core import convention as cv
from a1_core.rotations import quat_to_matrix
from a1_core.sensor_samples import SAMPLE_FIELDS
from a1_core.sensors import QUATERNION_NORM_TOLERANCE, RAW_MAGNITUDE_LIMITS, RawSensors

NS = 1_000_000_000


class MessageError(ValueError):
    """A message whose content cannot be used (wrong joints, non-finite values)."""


def stamp_ns(header) -> int:
    return int(header.stamp.sec) * NS + int(header.stamp.nanosec)


def ns_to_sec_nsec(ns: int) -> tuple[int, int]:
    return int(ns // NS), int(ns % NS)


def _finite(values: np.ndarray, what: str) -> np.ndarray:
    if not np.all(np.isfinite(values)):
        raise MessageError(f"non-finite value in {what}")
    return values


class SensorParts(NamedTuple):
    """The numbers the estimator takes from its four input messages, whatever decoded them (an
    rclpy or rosbags message here, raw CDR bytes in `a1_ros.wire`)."""

    stamp_ns: int  # of the joint states
    joint_names: tuple[str, ...]
    joint_position: np.ndarray
    joint_velocity: np.ndarray
    joint_effort: np.ndarray
    imu_orientation: np.ndarray  # x, y, z, w
    imu_angular_velocity: np.ndarray
    imu_linear_acceleration: np.ndarray
    foot_forces: np.ndarray  # one row per foot
    odom_position: np.ndarray
    odom_orientation: np.ndarray  # x, y, z, w
    odom_velocity_base: np.ndarray  # twist linear, base frame


@lru_cache(maxsize=8)
def canonical_order(names: tuple[str, ...]) -> tuple[np.ndarray, float]:
    """(index of each canonical joint in `names`, factor to canonical signs): joint states name the URDF's
    joints (a1_core.convention.joint_state_mapping), in any order."""
    mapping = cv.joint_state_mapping(names)
    if mapping is None:
        raise MessageError(
            f"joint_states names {list(names)} are not the A1 URDF's 12 joints {list(cv.JOINT_STATE_NAMES)}"
        )
    order, factor = mapping
    order.flags.writeable = False  # shared by every caller through the cache
    return order, factor


def _vector(v) -> list[float]:
    return [v.x, v.y, v.z]


def _f64(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float64)


# Each input message's share of SensorParts, stamp first (see `assemble_parts`).
def joint_fields(msg) -> tuple:
    return stamp_ns(msg.header), tuple(msg.name), _f64(msg.position), _f64(msg.velocity), _f64(msg.effort)


def imu_fields(msg) -> tuple:
    o = msg.orientation
    return (
        stamp_ns(msg.header),
        _f64([o.x, o.y, o.z, o.w]),
        _f64(_vector(msg.angular_velocity)),
        _f64(_vector(msg.linear_acceleration)),
    )


def contact_fields(msg) -> tuple:
    return stamp_ns(msg.header), _f64([_vector(f) for f in msg.force]).reshape(-1, 3)


def odom_fields(msg) -> tuple:
    q = msg.pose.pose.orientation
    return (
        stamp_ns(msg.header),
        _f64(_vector(msg.pose.pose.position)),
        _f64([q.x, q.y, q.z, q.w]),
        _f64(_vector(msg.twist.twist.linear)),
    )


def assemble_parts(joints: tuple, imu: tuple, contacts: tuple, odom: tuple) -> SensorParts:
    """SensorParts from the four messages' fields (the joint states' stamp is the sample's)."""
    return SensorParts(*joints, *imu[1:], *contacts[1:], *odom[1:])


def parts_from_messages(joint_state, imu, foot_contacts, odom) -> SensorParts:
    return assemble_parts(joint_fields(joint_state), imu_fields(imu), contact_fields(foot_contacts), odom_fields(odom))


_CHECKED = (  # SensorParts field, and its name in an error
    ("joint_position", "joint position"),
    ("joint_velocity", "joint velocity"),
    ("joint_effort", "joint effort"),
    ("imu_orientation", "imu orientation"),
    ("imu_angular_velocity", "imu gyro"),
    ("imu_linear_acceleration", "imu acceleration"),
    ("foot_forces", "foot force"),
    ("odom_position", "odometry position"),
    ("odom_orientation", "odometry orientation"),
    ("odom_velocity_base", "odometry velocity"),
)


@lru_cache(maxsize=8)
def _limits(sizes: tuple[int, ...]) -> np.ndarray:
    """Each value's magnitude limit, laid out as the checked fields are concatenated (orientations: by norm)."""
    return np.repeat([RAW_MAGNITUDE_LIMITS.get(field, np.inf) for field, _ in _CHECKED], sizes)


def _check_values(p: SensorParts) -> None:
    """Every value finite and not beyond what any reading can be (sensors.py's limits), and the orientations unit
    quaternions: a zero quaternion reads as a level robot, and an absurd value poisons the state filters for good.
    One comparison covers both (a NaN is never within a limit); the culprit is named only when one fails."""
    checked = [getattr(p, field).ravel() for field, _ in _CHECKED]
    flat = np.concatenate(checked)
    if not (np.abs(flat) <= _limits(tuple(len(c) for c in checked))).all():
        for (field, what), values in zip(_CHECKED, checked, strict=True):
            _finite(values, what)
            limit = RAW_MAGNITUDE_LIMITS.get(field, np.inf)
            worst = float(np.abs(values).max(initial=0.0))
            if worst > limit:
                raise MessageError(f"{what} of {worst:g} is beyond what any reading can be (|value| <= {limit:g})")
    for q, what in ((p.imu_orientation, "imu orientation"), (p.odom_orientation, "odometry orientation")):
        with np.errstate(over="ignore"):  # a huge component makes the norm inf, which is refused
            norm = float(np.sqrt(q @ q))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            raise MessageError(
                f"{what} has norm {norm:g}, not a unit quaternion (a driver without attitude sends zeros; the "
                "estimator needs the base orientation)"
            )


def raw_sensors_from_parts(p: SensorParts) -> RawSensors:
    """RawSensors in canonical joint order, world-frame base velocity; every value checked finite and possible."""
    order, factor = canonical_order(p.joint_names)
    if not (len(p.joint_position) == len(p.joint_velocity) == len(p.joint_effort) == len(order)):
        raise MessageError(
            f"joint_states carries {len(p.joint_position)} positions, {len(p.joint_velocity)} velocities and "
            f"{len(p.joint_effort)} efforts for 12 joints"
        )
    if len(p.foot_forces) != cv.NUM_LEGS:
        raise MessageError(f"foot_contacts has {len(p.foot_forces)} forces, expected 4")
    _check_values(p)
    return RawSensors(
        stamp=p.stamp_ns / NS,
        joint_position=factor * p.joint_position[order],
        joint_velocity=factor * p.joint_velocity[order],
        joint_torque=factor * p.joint_effort[order],
        imu_orientation=p.imu_orientation,
        imu_angular_velocity=p.imu_angular_velocity,
        imu_linear_acceleration=p.imu_linear_acceleration,
        foot_forces=p.foot_forces,
        base_position=p.odom_position,
        base_linear_velocity=quat_to_matrix(p.odom_orientation) @ p.odom_velocity_base,
    )


def parts_from_sample_arrays(stamps: np.ndarray, arrays: dict[str, np.ndarray]) -> list[SensorParts]:
    """The SensorParts of each sample in a1_msgs/SensorSamples arrays (rclpy, rosbags or raw decoding)."""
    n = len(stamps)
    split = {}
    for name, width in SAMPLE_FIELDS:
        values = np.asarray(arrays[name], dtype=np.float64)
        if values.shape != (n * width,):
            raise MessageError(f"sensor_samples field {name} holds {values.size} values for {n} samples of {width}")
        split[name] = values.reshape(n, width)
    return [
        SensorParts(
            int(stamps[i]),
            cv.JOINT_NAMES,
            split["joint_position"][i],
            split["joint_velocity"][i],
            split["joint_effort"][i],
            split["imu_orientation"][i],
            split["imu_angular_velocity"][i],
            split["imu_linear_acceleration"][i],
            split["foot_force"][i].reshape(cv.NUM_LEGS, 3),
            split["odom_position"][i],
            split["odom_orientation"][i],
            split["odom_linear_velocity"][i],
        )
        for i in range(n)
    ]


def parts_from_samples_message(msg) -> list[SensorParts]:
    """SensorParts of each sample of an a1_msgs/SensorSamples message (rclpy or rosbags)."""
    return parts_from_sample_arrays(
        np.asarray(msg.stamp_ns, dtype=np.int64), {name: msg.__getattribute__(name) for name, _ in SAMPLE_FIELDS}
    )


def raw_sensors_from_messages(joint_state, imu, foot_contacts, odom) -> RawSensors:
    """RawSensors from JointState, Imu, a1_msgs/FootContacts and nav_msgs/Odometry (twist in base frame)."""
    return raw_sensors_from_parts(parts_from_messages(joint_state, imu, foot_contacts, odom))
