"""The estimator's four inputs decoded straight from their CDR bytes.

rclpy's deserialisation builds a full Python message (twelve joint-name strings, three 9-element
covariances, two 36-element ones) only for the estimator to copy a few numbers out of it: about
0.3 ms of the control step's critical path per sample. These readers take the same numbers from
the bytes with `a1_ros.cdr_templates.CdrReader`, for plain CDR (XCDR1, what rmw_fastrtps sends).
Any other encapsulation goes through rclpy and `a1_core.messages`, so every input is still read;
either way the result is the tuple `messages.joint_fields` & co. return, tested equal.
"""

from __future__ import annotations

import struct

from a1_core import messages

from a1_ros.cdr_templates import CdrReader

_PLAIN_CDR = (0, 1)  # encapsulation ids CDR_BE, CDR_LE


def _joint_states(r: CdrReader) -> tuple:
    stamp = r.stamp_and_frame()
    names = tuple(r.string() for _ in range(r.u32()))
    return stamp, names, r.f64_sequence(), r.f64_sequence(), r.f64_sequence()


def _imu(r: CdrReader) -> tuple:
    stamp = r.stamp_and_frame()
    orientation = r.f64(4)
    r.skip_f64(9)
    angular = r.f64(3)
    r.skip_f64(9)
    return stamp, orientation, angular, r.f64(3)


def _foot_contacts(r: CdrReader) -> tuple:
    stamp = r.stamp_and_frame()
    for _ in range(r.u32()):  # leg names
        r.skip_string()
    count = r.u32()
    return stamp, r.f64(3 * count).reshape(count, 3)


def _odometry(r: CdrReader) -> tuple:
    stamp = r.stamp_and_frame()
    r.skip_string()  # child_frame_id
    position, orientation = r.f64(3), r.f64(4)
    r.skip_f64(36)
    return stamp, position, orientation, r.f64(3)


_READERS = {"joint_states": _joint_states, "imu": _imu, "foot_contacts": _foot_contacts, "odom": _odometry}
_FROM_MESSAGE = {
    "joint_states": messages.joint_fields,
    "imu": messages.imu_fields,
    "foot_contacts": messages.contact_fields,
    "odom": messages.odom_fields,
}


def decode_input(key: str, data: bytes, message_type=None) -> tuple:
    """The fields of serialised input `key` (joint_states, imu, foot_contacts or odom), stamp first.
    `message_type` decodes encapsulations other than plain CDR through rclpy. A truncated or
    malformed message raises ValueError."""
    if len(data) < 12:
        raise ValueError(f"{key} message of {len(data)} bytes is truncated")
    if data[0] != 0 or data[1] not in _PLAIN_CDR:
        if message_type is None:
            raise ValueError(f"{key} message has encapsulation {bytes(data[:2]).hex()}, not plain CDR")
        from rclpy.serialization import deserialize_message

        return _FROM_MESSAGE[key](deserialize_message(data, message_type))
    try:
        return _READERS[key](CdrReader(data))
    except (struct.error, UnicodeDecodeError) as err:
        raise ValueError(f"{key} message of {len(data)} bytes is malformed: {err}") from None
    except ValueError as err:  # CdrOverrunError: a string or a sequence longer than the bytes
        raise ValueError(f"{key} message of {len(data)} bytes is truncated: {err}") from None
