"""The generic CDR codec (a1_ros.cdr_codec through a1_ros.wire) against rclpy's serialisation of built messages:
what one control step's messages cost each way, per message, in the same process."""

from __future__ import annotations

import timeit
from collections.abc import Callable
from functools import partial
from types import SimpleNamespace
from typing import Any

import numpy as np


def _best_us(call: Callable[[], object], number: int = 2000, repeat: int = 7) -> float:
    """The fastest of `repeat` runs, per call: the least disturbed by other load on the machine."""
    return min(timeit.repeat(call, number=number, repeat=repeat)) / number * 1e6


def _row(codec: float, rclpy: float) -> dict[str, float]:
    return {"codec_us": round(codec, 2), "rclpy_us": round(rclpy, 2), "speedup": round(rclpy / codec, 2)}


def codec_vs_rclpy() -> dict[str, Any]:
    from a1_core import convention as cv
    from a1_core import messages
    from a1_core.sensor_samples import sample_arrays
    from a1_core.sensors import RawSensors
    from a1_msgs.msg import FeedbackState, FootContacts, SensorSamples
    from a1_ros import ros_io, wire
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import Imu, JointState

    rng = np.random.default_rng(0)
    quat = rng.normal(size=4)
    raw = RawSensors(
        stamp=1.0,
        joint_position=rng.normal(size=12),
        joint_velocity=rng.normal(size=12),
        joint_torque=rng.normal(size=12),
        imu_orientation=quat / np.linalg.norm(quat),
        imu_angular_velocity=rng.normal(size=3),
        imu_linear_acceleration=rng.normal(size=3),
        foot_forces=rng.normal(size=(4, 3)),
        base_position=rng.normal(size=3),
        base_linear_velocity=rng.normal(size=3),
    )
    contact, ns, values, q = rng.random(4), 12 * 10**9 + 5, rng.normal(size=12), cv.NOMINAL_POSE.copy()
    sensors = wire.SensorEncoders(ros_io.BASE_FRAME, ros_io.WORLD_FRAME)
    feedback = wire.FeedbackEncoders(ros_io.BASE_FRAME)
    outputs = wire.PolicyOutputEncoders(["joint_position"], [12])

    def feedback_msg() -> FeedbackState:
        msg = FeedbackState(name="joint_position", step=3, values=values.tolist())
        msg.header.stamp, msg.header.frame_id = ros_io.to_time(ns), ros_io.BASE_FRAME
        return msg

    rclpy_sensors = {
        "joint_states": lambda: serialize_message(ros_io.joint_state_msg(ns, raw)),
        "imu": lambda: serialize_message(ros_io.imu_msg(ns, raw)),
        "foot_contacts": lambda: serialize_message(ros_io.foot_contacts_msg(ns, raw, contact)),
    }
    encode = {  # message: (codec, rclpy from a built message)
        "feedback_state": (
            lambda: feedback.pack("joint_position", ns, 3, values),
            lambda: serialize_message(feedback_msg()),
        ),
        "joint_targets": (
            lambda: outputs.targets(ns, 3, q),
            lambda: serialize_message(ros_io.joint_targets_msg(ns, 3, q, safe_hold=False)),
        ),
    }
    whole_sample = _best_us(lambda: sensors.sample(ns, raw, contact))
    whole_sample_rclpy = sum(_best_us(call) for call in rclpy_sensors.values())
    data = dict(zip(("clock", "joint_states", "imu", "foot_contacts"), sensors.sample(ns, raw, contact), strict=True))
    data["feedback_state"] = serialize_message(feedback_msg())
    inputs = {  # input: (message type, the fields the estimator takes from a message)
        "joint_states": (JointState, messages.joint_fields),
        "imu": (Imu, messages.imu_fields),
        "foot_contacts": (FootContacts, messages.contact_fields),
    }
    decode: dict[str, dict[str, float]] = {}
    for key, (message_type, take_fields) in inputs.items():
        raw_bytes = data[key]
        codec = _best_us(partial(wire.decode_input, key, raw_bytes))
        rclpy = _best_us(lambda: take_fields(deserialize_message(raw_bytes, message_type)))  # noqa: B023 - run here
        decode[key] = _row(codec, rclpy)
    codec = _best_us(lambda: wire.decode_feedback_state(data["feedback_state"]))
    rclpy = _best_us(lambda: deserialize_message(data["feedback_state"], FeedbackState))
    decode["feedback_state"] = _row(codec, rclpy)
    encode_result: dict[str, dict[str, Any]] = {}
    for key, (codec_call, rclpy_call) in encode.items():
        codec, rclpy = _best_us(codec_call), _best_us(rclpy_call)
        encode_result[key] = _row(codec, rclpy)
    encode_result["sensor_sample"] = {
        **_row(whole_sample, whole_sample_rclpy),
        "note": "joint_states + imu + foot_contacts (+ /clock for the codec); rclpy builds each message first",
    }
    samples_encoder = wire.SamplesEncoder(ros_io.BASE_FRAME)

    def built(batch: list) -> SensorSamples:
        msg = SensorSamples()
        for name, values in sample_arrays(batch).items():
            setattr(msg, name, values)
        return msg

    for count in (1, 20):  # a realtime sample, a lockstep control period
        batch = [(ns + i, raw, rng.normal(size=3)) for i in range(count)]
        encode_result[f"sensor_samples_{count}"] = _row(
            _best_us(partial(lambda b: samples_encoder.pack(sample_arrays(b), ns), batch)),
            _best_us(partial(lambda b: serialize_message(built(b)), batch)),
        )
        batch_bytes = serialize_message(built(batch))
        decode[f"sensor_samples_{count}"] = _row(
            _best_us(partial(wire.decode_sensor_samples, batch_bytes)),
            _best_us(
                partial(
                    lambda b: messages.parts_from_samples_message(deserialize_message(b, SensorSamples)), batch_bytes
                )
            ),
        )
    pairs = [("odom", "base_link")] + [("trunk", f"link_{i}") for i in range(12)]  # the A1's dynamic /tf
    transforms = [
        SimpleNamespace(parent=parent, child=child, translation=rng.normal(size=3), rotation=rng.normal(size=4))
        for parent, child in pairs
    ]
    tf = wire.TransformsEncoder(pairs)
    encode_result["tf"] = _row(
        _best_us(lambda: tf.pack(ns, transforms)),
        _best_us(lambda: serialize_message(ros_io.tf_message(ns, transforms))),
    )
    return {
        "what": "us per message, fastest of 7 runs of 2000; rclpy = build the message and serialise_message, or "
        "deserialize_message and take the fields the node uses",
        "encode": encode_result,
        "decode": decode,
    }
