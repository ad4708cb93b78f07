"""The estimator's byte-level input decoders against rclpy's deserialisation and a1_core.messages."""

import numpy as np
import pytest
from a1_core import messages
from a1_ros import ros_io
from a1_ros.wire import decode_input
from rclpy.serialization import serialize_message
from sensor_samples import random_raw

FIELDS = {
    "joint_states": messages.joint_fields,
    "imu": messages.imu_fields,
    "foot_contacts": messages.contact_fields,
    "odom": messages.odom_fields,
}


@pytest.fixture(scope="module")
def raw_sample():
    return random_raw(np.random.default_rng(3))


@pytest.fixture
def sample_messages(raw_sample):
    """Fresh messages per test (tests edit them)."""
    raw = raw_sample
    ns = 12 * 10**9 + 345
    twist = np.array([0.1, -0.2, 0.3])
    return {
        "joint_states": ros_io.joint_state_msg(ns, raw),
        "imu": ros_io.imu_msg(ns, raw),
        "foot_contacts": ros_io.foot_contacts_msg(ns, raw, np.array([0.1, 0.9, 0.5, 1.0])),
        "odom": ros_io.odometry_msg(ns, raw.base_position, raw.imu_orientation, raw.base_linear_velocity, twist),
    }


def _assert_fields_equal(a: tuple, b: tuple) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y


@pytest.mark.parametrize("key", list(FIELDS))
def test_bytes_decode_to_the_fields_of_the_message(sample_messages, key):
    msg = sample_messages[key]
    _assert_fields_equal(decode_input(key, serialize_message(msg)), FIELDS[key](msg))


def test_any_joint_order_and_odd_frame_ids_decode(sample_messages):
    msg = sample_messages["joint_states"]
    msg.name = list(reversed(msg.name))
    msg.header.frame_id = "a frame id of odd length"
    fields = decode_input("joint_states", serialize_message(msg))
    _assert_fields_equal(fields, messages.joint_fields(msg))
    assert fields[1][0] == msg.name[0]


def test_decoded_sample_gives_the_message_paths_raw_sensors(sample_messages):
    m = sample_messages
    keys = ("joint_states", "imu", "foot_contacts", "odom")
    parts = messages.assemble_parts(*(decode_input(k, serialize_message(m[k])) for k in keys))
    fast = messages.raw_sensors_from_parts(parts)
    slow = messages.raw_sensors_from_messages(*(m[k] for k in keys))
    for name in vars(slow):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name))


def test_truncated_and_foreign_bytes_raise_value_errors(sample_messages):
    data = serialize_message(sample_messages["joint_states"])
    for cut in (8, 30, len(data) // 2, len(data) - 3):
        with pytest.raises(ValueError, match="joint_states"):
            decode_input("joint_states", data[:cut])
    xcdr2 = bytes([0, 7]) + data[2:]
    with pytest.raises(ValueError, match="encapsulation"):
        decode_input("joint_states", xcdr2)


def test_other_encapsulations_go_through_rclpy(sample_messages, monkeypatch):
    import rclpy.serialization
    from sensor_msgs.msg import Imu

    msg = sample_messages["imu"]
    data = bytearray(serialize_message(msg))
    data[1] = 0x7  # XCDR2 little-endian: not for the plain-CDR reader
    seen = []

    def deserialize(raw, message_type):
        seen.append((bytes(raw), message_type))
        return msg

    monkeypatch.setattr(rclpy.serialization, "deserialize_message", deserialize)
    _assert_fields_equal(decode_input("imu", bytes(data), Imu), messages.imu_fields(msg))
    assert seen == [(bytes(data), Imu)]


def test_joints_other_than_the_urdfs_are_a_message_error(sample_messages):
    m = sample_messages
    joints = m["joint_states"]
    joints.name = [*joints.name[:-1], "tail_joint"]
    parts = messages.assemble_parts(
        decode_input("joint_states", serialize_message(joints)),
        messages.imu_fields(m["imu"]),
        messages.contact_fields(m["foot_contacts"]),
        messages.odom_fields(m["odom"]),
    )
    with pytest.raises(messages.MessageError, match="URDF.s 12 joints"):
        messages.raw_sensors_from_parts(parts)


NUMBER_FIELDS = [f for f in messages.SensorParts._fields if f not in ("stamp_ns", "joint_names")]


def test_every_number_a_sample_carries_is_checked_for_finiteness():
    """A field left out of the check reaches the filters: a NaN odometry orientation made a NaN world velocity
    that the filter carried until the next reset."""
    assert sorted(field for field, _ in messages._CHECKED) == sorted(NUMBER_FIELDS)


@pytest.mark.parametrize(("field", "what"), messages._CHECKED)
def test_a_non_finite_value_is_named(sample_messages, field, what):
    m = sample_messages
    parts = messages.parts_from_messages(m["joint_states"], m["imu"], m["foot_contacts"], m["odom"])
    broken = getattr(parts, field).copy()
    broken.ravel()[-1] = np.nan
    with pytest.raises(messages.MessageError, match=f"non-finite value in {what}"):
        messages.raw_sensors_from_parts(parts._replace(**{field: broken}))
