"""Pre-serialised sensor messages: the sim node's 500 Hz stream without building Python messages.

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

import numpy as np
from a1_msgs.msg import FootContacts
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
