"""Pre-serialised messages: the sim node's sensor stream and the estimator's feedback states
without building Python messages; and `CdrReader`, the one cursor the raw decoders (feedback states
here, the estimator's inputs in a1_ros.sensor_cdr) read CDR bytes with.

Building a Python JointState/Imu/FootContacts and converting it for publication costs tens of
microseconds per message; at 500 Hz and four messages per sample that is a large share of a core.
Each message here has fixed parts (frame ids, joint and leg names, covariances) and numeric
fields only, so it is serialised once by rclpy with distinct sentinel values, the offsets of those
sentinels are found in the bytes, and every sample packs its numbers into a copy of the template.
The bytes decode to exactly the message the ros_io builders make (tested field for field; only
CDR padding bytes, which rclpy leaves uninitialised, can differ), and `Publisher.publish` sends
bytes as they are.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from a1_core import convention as cv
from a1_core.sensors import RawSensors
from a1_msgs.msg import FeedbackState, FootContacts
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from a1_ros.ros_io import NS, base_twist

_SEC, _NANOSEC = 0x1234567, 0x2468ACE  # sentinel stamp (distinct from every other field's bytes)
STAMP_BLOCK = ("iI", [_SEC, _NANOSEC])
Block = tuple[str, Sequence[float]]  # a field block's struct format and its sentinel values


def stamp_fields(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of a stamp in ns, the values a template's STAMP_BLOCK takes."""
    return int(ns // NS), int(ns % NS)


def sentinels(base: float, count: int) -> list[float]:
    return [base + 0.125 * i for i in range(count)]


class CdrTemplate:
    """One message's serialised bytes plus where each numeric block lives in them.

    Build the message with distinct sentinel values in the blocks (see `sentinels`), name each block
    with its struct format and sentinel values, and `pack` writes new values over them.
    """

    def __init__(self, message, blocks: Mapping[str, Block]) -> None:
        self.data = serialize_message(message)
        if self.data[1] != 1:
            raise RuntimeError("expected little-endian CDR from rclpy")
        self.blocks = {}
        for name, (fmt, values) in blocks.items():
            packed = struct.pack("<" + fmt, *values)
            offset = self.data.find(packed)
            if offset < 0 or self.data.find(packed, offset + 1) >= 0:
                raise RuntimeError(f"cannot place field block '{name}' in the serialised template")
            self.blocks[name] = (struct.Struct("<" + fmt), offset)

    def pack(self, **values) -> bytes:
        buf = bytearray(self.data)
        for name, arg in values.items():
            layout, offset = self.blocks[name]
            layout.pack_into(buf, offset, *arg)
        return bytes(buf)


def sentinel_stamp() -> Time:
    return Time(sec=_SEC, nanosec=_NANOSEC)


class SensorTemplates:
    """Serialised /clock, /a1/joint_states, /a1/imu and /a1/foot_contacts for one sample, and odometry."""

    def __init__(self, base_frame: str, world_frame: str) -> None:
        stamp = STAMP_BLOCK
        joints = JointState()
        joints.header.stamp, joints.header.frame_id = sentinel_stamp(), base_frame
        joints.name = list(cv.JOINT_STATE_NAMES)  # the URDF's names and signs (a1_core.convention)
        joints.position, joints.velocity, joints.effort = (sentinels(b, 12) for b in (1e5, 2e5, 3e5))
        self.joints = CdrTemplate(
            joints,
            {
                "stamp": stamp,
                "position": ("12d", joints.position),
                "velocity": ("12d", joints.velocity),
                "effort": ("12d", joints.effort),
            },
        )
        imu = Imu()
        imu.header.stamp, imu.header.frame_id = sentinel_stamp(), base_frame
        quat, gyro, accel = sentinels(4e5, 4), sentinels(5e5, 3), sentinels(6e5, 3)
        imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = quat
        imu.angular_velocity = Vector3(x=gyro[0], y=gyro[1], z=gyro[2])
        imu.linear_acceleration = Vector3(x=accel[0], y=accel[1], z=accel[2])
        self.imu = CdrTemplate(
            imu, {"stamp": stamp, "orientation": ("4d", quat), "gyro": ("3d", gyro), "accel": ("3d", accel)}
        )
        contacts = FootContacts()
        contacts.header.stamp, contacts.header.frame_id = sentinel_stamp(), world_frame
        contacts.leg_names = list(cv.LEG_NAMES)
        forces, contact = sentinels(7e5, 12), sentinels(8e5, 4)
        contacts.force = [Vector3(x=forces[3 * i], y=forces[3 * i + 1], z=forces[3 * i + 2]) for i in range(4)]
        contacts.contact = contact
        self.contacts = CdrTemplate(contacts, {"stamp": stamp, "force": ("12d", forces), "contact": ("4d", contact)})
        self.clock = CdrTemplate(Clock(clock=sentinel_stamp()), {"stamp": stamp})
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = sentinel_stamp(), world_frame, base_frame
        position, orientation = sentinels(1.1e6, 3), sentinels(1.2e6, 4)
        linear, angular = sentinels(1.3e6, 3), sentinels(1.4e6, 3)
        odom.pose.pose.position = Point(x=position[0], y=position[1], z=position[2])
        o = odom.pose.pose.orientation
        o.x, o.y, o.z, o.w = orientation
        odom.twist.twist.linear = Vector3(x=linear[0], y=linear[1], z=linear[2])
        odom.twist.twist.angular = Vector3(x=angular[0], y=angular[1], z=angular[2])
        self.odom = CdrTemplate(
            odom,
            {
                "stamp": stamp,
                "position": ("3d", position),
                "orientation": ("4d", orientation),
                "linear": ("3d", linear),
                "angular": ("3d", angular),
            },
        )

    def odometry(
        self, ns: int, position: np.ndarray, orientation: np.ndarray, linear_world: np.ndarray, angular: np.ndarray
    ) -> bytes:
        """nav_msgs/Odometry bytes equal to ros_io.odometry_msg's (twist in the base frame)."""
        linear, angular = base_twist(orientation, linear_world, angular)
        return self.odom.pack(
            stamp=stamp_fields(ns),
            position=np.asarray(position, dtype=np.float64).tolist(),
            orientation=np.asarray(orientation, dtype=np.float64).tolist(),
            linear=linear.tolist(),
            angular=angular.tolist(),
        )

    def sample(self, ns: int, raw: RawSensors, contact: np.ndarray) -> tuple[bytes, bytes, bytes, bytes]:
        """(clock, joint_states, imu, foot_contacts) bytes for the sample at `ns`."""
        stamp = stamp_fields(ns)
        return (
            self.clock.pack(stamp=stamp),
            self.joints.pack(
                stamp=stamp,
                position=(cv.SIGN * raw.joint_position).tolist(),
                velocity=(cv.SIGN * raw.joint_velocity).tolist(),
                effort=(cv.SIGN * raw.joint_torque).tolist(),
            ),
            self.imu.pack(
                stamp=stamp,
                orientation=raw.imu_orientation.tolist(),
                gyro=raw.imu_angular_velocity.tolist(),
                accel=raw.imu_linear_acceleration.tolist(),
            ),
            self.contacts.pack(stamp=stamp, force=raw.foot_forces.ravel().tolist(), contact=np.ravel(contact).tolist()),
        )


SENTINEL_STEP = 0x13579BD  # sentinel control step


class FeedbackTemplates:
    """Serialised a1_msgs/FeedbackState per (state name, size): the estimator's ten messages per sample."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        self._templates: dict[tuple[str, int], CdrTemplate] = {}

    def pack(self, name: str, ns: int, step: int, values: np.ndarray) -> bytes:
        key = (name, len(values))
        template = self._templates.get(key)
        if template is None:
            msg = FeedbackState(name=name, step=SENTINEL_STEP, values=sentinels(9e5, len(values)))
            msg.header.stamp, msg.header.frame_id = sentinel_stamp(), self.frame_id
            blocks: dict[str, Block] = {"stamp": STAMP_BLOCK, "step": ("I", [SENTINEL_STEP])}
            if len(values):
                blocks["values"] = (f"{len(values)}d", msg.values.tolist())
            template = self._templates[key] = CdrTemplate(msg, blocks)
        fields = {"stamp": stamp_fields(ns), "step": (int(step),)}
        if len(values):
            fields["values"] = np.asarray(values, dtype=np.float64).tolist()
        return template.pack(**fields)


@dataclass(frozen=True)
class FeedbackSample:
    """A decoded FeedbackState: what the policy node needs, without building a Python message."""

    stamp_ns: int
    name: str
    step: int
    values: np.ndarray


class CdrOverrunError(ValueError):
    """A string or an array that runs past the end of the message."""


class CdrReader:
    """A cursor over one serialised message's body (after the 4-byte encapsulation header), either byte
    order. Plain CDR (XCDR1) aligns float64 to 8 bytes, XCDR2 to 4; offsets count from the body's start.
    Reading past the end raises struct.error (a number) or CdrOverrunError (a string or an array)."""

    __slots__ = ("body", "pos", "e", "align8")

    def __init__(self, data: bytes) -> None:
        self.body = memoryview(data)[4:]
        self.e = "<" if data[1] & 1 else ">"
        self.align8 = 8 if data[1] in (0, 1) else 4
        self.pos = 0

    def stamp_and_frame(self) -> int:
        """The std_msgs/Header that opens the message: its stamp in ns (the frame id is skipped)."""
        sec, nanosec = struct.unpack_from(self.e + "iI", self.body, 0)
        self.pos = 8
        self.skip_string()
        return sec * NS + nanosec

    def u32(self) -> int:
        self.pos = (self.pos + 3) & ~3
        (value,) = struct.unpack_from(self.e + "I", self.body, self.pos)
        self.pos += 4
        return value

    def string(self) -> str:
        length = self.u32()
        start = self.pos
        self.pos += length
        if self.pos > len(self.body):
            raise CdrOverrunError("a string runs past the end of the message")
        return bytes(self.body[start : self.pos - 1]).decode()

    def skip_string(self) -> None:
        length = self.u32()  # read first: `self.pos += self.u32()` would add to the unaligned position
        self.pos += length

    def f64(self, count: int) -> np.ndarray:
        if count == 0:
            return np.zeros(0)
        self.pos = (self.pos + self.align8 - 1) // self.align8 * self.align8
        if self.pos + 8 * count > len(self.body):
            raise CdrOverrunError(f"{count} float64 values run past the end of the message")
        values = np.frombuffer(self.body, self.e + "f8", count, self.pos).astype(np.float64)
        self.pos += 8 * count
        return values

    def f64_sequence(self) -> np.ndarray:
        return self.f64(self.u32())

    def skip_f64(self, count: int) -> None:
        self.pos = (self.pos + self.align8 - 1) // self.align8 * self.align8 + 8 * count


def decode_feedback_state(data: bytes) -> FeedbackSample:
    """Decode serialised a1_msgs/FeedbackState bytes (XCDR1 or XCDR2, either byte order); malformed
    bytes raise ValueError (UnicodeDecodeError, a ValueError, for a name that is not UTF-8)."""
    if len(data) < 24:
        raise ValueError(f"FeedbackState of {len(data)} bytes is truncated")
    reader = CdrReader(data)
    try:
        stamp = reader.stamp_and_frame()
        name = reader.string()
        step, count = reader.u32(), reader.u32()
    except (struct.error, CdrOverrunError) as err:  # a length that runs past the end
        raise ValueError(f"FeedbackState of {len(data)} bytes is truncated: {err}") from None
    try:
        values = reader.f64(count)
    except CdrOverrunError:
        raise ValueError(f"FeedbackState '{name}' declares {count} values but holds fewer") from None
    return FeedbackSample(stamp, name, int(step), values)
