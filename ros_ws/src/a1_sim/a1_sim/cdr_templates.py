"""Pre-serialised messages: the sim node's sensor stream and the estimator's feedback states
without building Python messages, and a decoder for feedback states.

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
from dataclasses import dataclass

import numpy as np
from a1_msgs.msg import FeedbackState, FootContacts
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

from a1_sim import convention as cv
from a1_sim.ros_io import NS
from a1_sim.sensors import RawSensors

_SEC, _NANOSEC = 0x1234567, 0x2468ACE  # sentinel stamp (distinct from every other field's bytes)


def _sentinels(base: float, count: int) -> list[float]:
    return [base + 0.125 * i for i in range(count)]


class _Template:
    """One message's serialised bytes plus where each numeric block lives in them."""

    def __init__(self, message, blocks: dict[str, tuple[str, list[float] | list[int]]]) -> None:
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


def _stamp() -> Time:
    return Time(sec=_SEC, nanosec=_NANOSEC)


class SensorTemplates:
    """Serialised /clock, /a1/joint_states, /a1/imu and /a1/foot_contacts for one sample."""

    def __init__(self, base_frame: str, world_frame: str) -> None:
        stamp = ("iI", [_SEC, _NANOSEC])
        joints = JointState()
        joints.header.stamp, joints.header.frame_id = _stamp(), base_frame
        joints.name = list(cv.JOINT_NAMES)
        joints.position, joints.velocity, joints.effort = (_sentinels(b, 12) for b in (1e5, 2e5, 3e5))
        self.joints = _Template(
            joints,
            {
                "stamp": stamp,
                "position": ("12d", joints.position),
                "velocity": ("12d", joints.velocity),
                "effort": ("12d", joints.effort),
            },
        )
        imu = Imu()
        imu.header.stamp, imu.header.frame_id = _stamp(), base_frame
        quat, gyro, accel = _sentinels(4e5, 4), _sentinels(5e5, 3), _sentinels(6e5, 3)
        imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = quat
        imu.angular_velocity = Vector3(x=gyro[0], y=gyro[1], z=gyro[2])
        imu.linear_acceleration = Vector3(x=accel[0], y=accel[1], z=accel[2])
        self.imu = _Template(
            imu, {"stamp": stamp, "orientation": ("4d", quat), "gyro": ("3d", gyro), "accel": ("3d", accel)}
        )
        contacts = FootContacts()
        contacts.header.stamp, contacts.header.frame_id = _stamp(), world_frame
        contacts.leg_names = list(cv.LEG_NAMES)
        forces, contact = _sentinels(7e5, 12), _sentinels(8e5, 4)
        contacts.force = [Vector3(x=forces[3 * i], y=forces[3 * i + 1], z=forces[3 * i + 2]) for i in range(4)]
        contacts.contact = contact
        self.contacts = _Template(contacts, {"stamp": stamp, "force": ("12d", forces), "contact": ("4d", contact)})
        self.clock = _Template(Clock(clock=_stamp()), {"stamp": stamp})

    def sample(self, ns: int, raw: RawSensors, contact: np.ndarray) -> tuple[bytes, bytes, bytes, bytes]:
        """(clock, joint_states, imu, foot_contacts) bytes for the sample at `ns`."""
        stamp = (int(ns // NS), int(ns % NS))
        return (
            self.clock.pack(stamp=stamp),
            self.joints.pack(
                stamp=stamp,
                position=raw.joint_position.tolist(),
                velocity=raw.joint_velocity.tolist(),
                effort=raw.joint_torque.tolist(),
            ),
            self.imu.pack(
                stamp=stamp,
                orientation=raw.imu_orientation.tolist(),
                gyro=raw.imu_angular_velocity.tolist(),
                accel=raw.imu_linear_acceleration.tolist(),
            ),
            self.contacts.pack(stamp=stamp, force=raw.foot_forces.ravel().tolist(), contact=np.ravel(contact).tolist()),
        )


_STEP = 0x13579BD  # sentinel control step


class FeedbackTemplates:
    """Serialised a1_msgs/FeedbackState per (state name, size): the estimator's ten messages per sample."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        self._templates: dict[tuple[str, int], _Template] = {}

    def pack(self, name: str, ns: int, step: int, values: np.ndarray) -> bytes:
        key = (name, len(values))
        template = self._templates.get(key)
        if template is None:
            msg = FeedbackState(name=name, step=_STEP, values=_sentinels(9e5, len(values)))
            msg.header.stamp, msg.header.frame_id = _stamp(), self.frame_id
            blocks = {"stamp": ("iI", [_SEC, _NANOSEC]), "step": ("I", [_STEP])}
            if len(values):
                blocks["values"] = (f"{len(values)}d", msg.values.tolist())
            template = self._templates[key] = _Template(msg, blocks)
        fields = {"stamp": (int(ns // NS), int(ns % NS)), "step": (int(step),)}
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


def _string(data: bytes | memoryview, offset: int, little: bool) -> tuple[str, int]:
    (length,) = struct.unpack_from("<I" if little else ">I", data, offset)
    start = offset + 4
    return bytes(data[start : start + length - 1]).decode(), start + length


def decode_feedback_state(data: bytes) -> FeedbackSample:
    """Decode serialised a1_msgs/FeedbackState bytes (XCDR1 or XCDR2, either byte order).

    Offsets count from the end of the 4-byte encapsulation header; XCDR1 aligns float64 to 8
    bytes, XCDR2 to 4.
    """
    if len(data) < 24:
        raise ValueError(f"FeedbackState of {len(data)} bytes is truncated")
    little = bool(data[1] & 1)
    align8 = 8 if data[1] in (0, 1) else 4
    e = "<" if little else ">"
    body = memoryview(data)[4:]

    def align(pos: int, n: int) -> int:
        return (pos + n - 1) // n * n

    sec, nanosec = struct.unpack_from(e + "iI", body, 0)
    _, pos = _string(body, 8, little)  # frame_id
    name, pos = _string(body, align(pos, 4), little)
    pos = align(pos, 4)
    step, count = struct.unpack_from(e + "II", body, pos)
    pos = align(pos + 8, align8) if count else pos + 8
    if pos + 8 * count > len(body):
        raise ValueError(f"FeedbackState '{name}' declares {count} values but holds fewer")
    values = np.frombuffer(body, dtype=e + "f8", count=count, offset=pos).astype(np.float64)
    return FeedbackSample(sec * NS + nanosec, name, int(step), values)
