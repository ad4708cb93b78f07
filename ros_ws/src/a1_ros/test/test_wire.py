"""The hot-path encoders' bytes decode to exactly the messages the builders in ros_io make, and the decoders read
what any publisher sends."""

import numpy as np
import pytest
from a1_core.messages import MessageError, parts_from_samples_message
from a1_core.sensor_samples import SAMPLE_FIELDS, sample_arrays
from a1_msgs.msg import FeedbackState, FootContacts, SensorSamples
from a1_ros import ros_io
from a1_ros.wire import (
    FeedbackBundleEncoder,
    FeedbackEncoders,
    FeedbackSample,
    PolicyOutputEncoders,
    SamplesEncoder,
    SensorEncoders,
    TransformsEncoder,
    decode_feedback_state,
    decode_feedback_states,
    decode_sensor_samples,
)
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from sensor_samples import random_raw


@pytest.mark.parametrize("seed", range(5))
def test_sensor_encoders_deserialise_to_the_reference_messages(seed):
    """Field for field (CDR padding bytes are not initialised by rclpy's serialiser, so bytes may differ there)."""
    rng = np.random.default_rng(seed)
    raw = random_raw(rng)
    contact = rng.random(4)
    ns = int(rng.integers(0, 10**12))
    encoders = SensorEncoders(ros_io.BASE_FRAME, ros_io.WORLD_FRAME)
    clock, joints, imu, contacts = encoders.sample(ns, raw, contact)
    assert deserialize_message(clock, Clock) == Clock(clock=ros_io.to_time(ns))
    assert deserialize_message(joints, JointState) == ros_io.joint_state_msg(ns, raw)
    assert deserialize_message(imu, Imu) == ros_io.imu_msg(ns, raw)
    assert deserialize_message(contacts, FootContacts) == ros_io.foot_contacts_msg(ns, raw, contact)
    assert len(contacts) == len(serialize_message(ros_io.foot_contacts_msg(ns, raw, contact)))
    angular = rng.normal(size=3)
    velocities = (raw.base_position, raw.imu_orientation, raw.base_linear_velocity, angular)
    odom = encoders.odometry(ns, *velocities)
    assert deserialize_message(odom, Odometry) == ros_io.odometry_msg(ns, *velocities)


@pytest.mark.parametrize("name, size", [("phase", 2), ("joint_position", 12), ("gravity_vector", 3), ("empty", 0)])
def test_feedback_encoders_and_decoder_agree_with_rclpy(name, size):
    rng = np.random.default_rng(size)
    encoders = FeedbackEncoders(ros_io.BASE_FRAME)
    for step in (0, 7, 2**32 - 1):
        values = rng.normal(size=size) * 100
        ns = int(rng.integers(0, 2**40))
        packed = encoders.pack(name, ns, step, values)
        msg = deserialize_message(packed, FeedbackState)
        assert (msg.name, msg.step, msg.header.frame_id) == (name, step, ros_io.BASE_FRAME)
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == ns
        np.testing.assert_array_equal(msg.values, values)
        reference = FeedbackState(name=name, step=step, values=values.tolist())
        reference.header.stamp, reference.header.frame_id = ros_io.to_time(ns), "some_frame"
        for data in (packed, serialize_message(reference)):  # also what any other publisher sends
            sample = decode_feedback_state(data)
            assert (sample.name, sample.step, sample.stamp_ns) == (name, step, ns)
            np.testing.assert_array_equal(sample.values, values)


def test_feedback_bundle_decodes_to_the_per_state_samples_and_reads_any_publishers_bytes():
    """The bundle carries exactly the values of the per-state messages; a message another publisher built
    (rclpy's serialiser, another frame) decodes the same way; a second layout re-encodes."""
    from a1_msgs.msg import FeedbackStates

    rng = np.random.default_rng(11)
    encoder = FeedbackBundleEncoder(ros_io.BASE_FRAME)
    for layout in ([("joint_position", 12), ("gravity_vector", 3), ("phase", 2)], [("phase", 2), ("empty", 0)]):
        for step in (0, 9, 2**32 - 1):
            ns = int(rng.integers(0, 2**40))
            samples = [FeedbackSample(ns, name, step, rng.normal(size=size) * 50) for name, size in layout]
            packed = encoder.pack(ns, step, samples)
            msg = deserialize_message(packed, FeedbackStates)
            assert (list(msg.names), list(msg.sizes), msg.step) == (
                [n for n, _ in layout],
                [z for _, z in layout],
                step,
            )
            reference = FeedbackStates(step=step, names=list(msg.names), sizes=list(msg.sizes), values=list(msg.values))
            reference.header.stamp, reference.header.frame_id = ros_io.to_time(ns), "elsewhere"
            for data in (packed, serialize_message(reference)):
                decoded = decode_feedback_states(data)
                assert list(decoded) == [n for n, _ in layout]
                for sample in samples:
                    got = decoded[sample.name]
                    assert (got.name, got.step, got.stamp_ns) == (sample.name, step, ns)
                    np.testing.assert_array_equal(got.values, sample.values)


@pytest.mark.parametrize(
    "names, sizes, values, problem",
    [
        (["joint_position", "phase"], [12], [0.0] * 14, "2 state names but 1 sizes"),
        (["joint_position", "phase"], [12, 2], [0.0] * 13, "add up to 14 values, the message carries 13"),
        (["phase", "phase"], [2, 2], [0.0] * 4, "appears twice"),
    ],
)
def test_an_inconsistent_feedback_bundle_is_a_named_error(names, sizes, values, problem):
    from a1_msgs.msg import FeedbackStates

    data = serialize_message(FeedbackStates(step=1, names=names, sizes=sizes, values=values))
    with pytest.raises(ValueError, match=problem):
        decode_feedback_states(data)


def test_every_cut_of_a_feedback_bundle_is_a_value_error():
    samples = [FeedbackSample(5, "joint_position", 3, np.ones(12)), FeedbackSample(5, "phase", 3, np.ones(2))]
    data = FeedbackBundleEncoder("base").pack(5, 3, samples)
    assert set(decode_feedback_states(data)) == {"joint_position", "phase"}  # whole, it decodes
    for length in range(len(data)):
        with pytest.raises(ValueError):
            decode_feedback_states(data[:length])


def test_truncated_feedback_state_is_a_named_error():
    data = FeedbackEncoders("base").pack("joint_position", 10, 1, np.zeros(12))
    with pytest.raises(ValueError, match="declares 12 values but the message holds fewer"):
        decode_feedback_state(data[:-9])
    with pytest.raises(ValueError, match="truncated"):
        decode_feedback_state(data[:10])


def test_policy_output_encoders_decode_to_the_built_messages():
    from a1_msgs.msg import JointTargets, PolicyStep
    from a1_ros.ros_io import joint_targets_msg, policy_step_msg

    rng = np.random.default_rng(4)
    labels, sizes = ["joint_position", "gravity_vector", "phase"], [12, 3, 2]
    encoders = PolicyOutputEncoders(labels, sizes)
    for step in (0, 1, 4000):
        ns = int(rng.integers(0, 10**12))
        q = rng.normal(size=12) * 2  # some beyond the joint limits: both clamp
        obs, net, action = rng.normal(size=17), rng.normal(size=24), rng.uniform(-1, 1, 12)
        targets = deserialize_message(encoders.targets(ns, step, q), JointTargets)
        assert targets == joint_targets_msg(ns, step, q, safe_hold=False)
        held = deserialize_message(encoders.targets(ns, step, q, safe_hold=True), JointTargets)
        assert held == joint_targets_msg(ns, step, q, safe_hold=True) and held.safe_hold
        packed = deserialize_message(encoders.policy_step(ns, step, obs, net, action, q), PolicyStep)
        assert packed == policy_step_msg(ns, step, labels, sizes, obs, net, action, q)


def test_every_cut_of_a_feedback_state_is_a_value_error():
    data = FeedbackEncoders("base").pack("joint_position", 10, 1, np.zeros(12))
    for length in range(len(data)):
        with pytest.raises(ValueError, match="truncated|holds fewer"):
            decode_feedback_state(data[:length])


def test_samples_encoder_deserialises_to_the_message_rclpy_builds():
    """One encoder serves batches of any size (one sample in realtime, a control period's in lockstep), in
    any order of sizes, and fills every field of every sample."""
    rng = np.random.default_rng(0)
    encoder = SamplesEncoder(ros_io.BASE_FRAME)
    for count in (1, 10, 3, 10, 1):
        samples = [(int(rng.integers(0, 2**40)), random_raw(rng), rng.normal(size=3)) for _ in range(count)]
        arrays = sample_arrays(samples)
        episode_start = int(rng.integers(0, 2**40))
        got = deserialize_message(encoder.pack(arrays, episode_start), SensorSamples)
        reference = SensorSamples(episode_start_ns=episode_start)
        reference.header.stamp, reference.header.frame_id = ros_io.to_time(samples[-1][0]), ros_io.BASE_FRAME
        for name, values in arrays.items():
            setattr(reference, name, values)
        assert got == reference
        np.testing.assert_array_equal(got.stamp_ns, [ns for ns, _, _ in samples])
        for name, width in SAMPLE_FIELDS:
            assert len(getattr(got, name)) == count * width


def test_samples_encoder_refuses_a_batch_that_does_not_add_up():
    rng = np.random.default_rng(0)
    arrays = sample_arrays([(5, random_raw(rng), np.zeros(3))])
    encoder = SamplesEncoder(ros_io.BASE_FRAME)
    with pytest.raises(ValueError, match="joint_velocity holds 11 values for 1 samples of 12"):
        encoder.pack({**arrays, "joint_velocity": arrays["joint_velocity"][:11]}, 0)
    with pytest.raises(ValueError, match="at least one sample"):
        encoder.pack(sample_arrays([]), 0)


def test_sensor_samples_decoder_reads_what_rclpy_serialises_as_rclpy_messages_give_it():
    rng = np.random.default_rng(3)
    msg = SensorSamples(episode_start_ns=5)
    for name, values in sample_arrays([(int(ns), random_raw(rng), rng.normal(size=3)) for ns in (7, 9, 11)]).items():
        setattr(msg, name, values)
    episode_start, decoded = decode_sensor_samples(serialize_message(msg))
    reference = parts_from_samples_message(msg)
    assert episode_start == 5 and [p.stamp_ns for p in decoded] == [7, 9, 11]
    for got, want in zip(decoded, reference, strict=True):
        for field, value in zip(got._fields, got, strict=True):
            np.testing.assert_array_equal(value, getattr(want, field), err_msg=field)
    short = SensorSamples(stamp_ns=[1], joint_position=[0.0] * 11)
    with pytest.raises(MessageError, match="joint_position holds 11 values for 1 samples of 12"):
        decode_sensor_samples(serialize_message(short))
    with pytest.raises(ValueError, match="truncated"):
        decode_sensor_samples(serialize_message(msg)[:100])


def test_transforms_encoder_deserialises_to_the_message_ros_io_builds():
    from collections import namedtuple

    from tf2_msgs.msg import TFMessage

    Transform = namedtuple("Transform", "parent child translation rotation")
    pairs = [("odom", "base_link"), ("trunk", "FR_hip"), ("FR_hip", "FR_thigh")]
    encoder = TransformsEncoder(pairs)
    rng = np.random.default_rng(1)
    for _ in range(3):
        ns = int(rng.integers(0, 2**40))
        transforms = [Transform(p, c, rng.normal(size=3), rng.normal(size=4)) for p, c in pairs]
        assert deserialize_message(encoder.pack(ns, transforms), TFMessage) == ros_io.tf_message(ns, transforms)
    with pytest.raises(ValueError, match="transform 1 is trunk -> FL_hip, not trunk -> FR_hip"):
        encoder.pack(0, [transforms[0], Transform("trunk", "FL_hip", np.zeros(3), np.zeros(4)), transforms[2]])


def test_sample_arrays_carry_each_sample_s_numbers_in_order():
    """What the simulator packs is what the estimator's parts give back, sample by sample (the odometry
    velocity returns in the world frame, rotated by the sample's orientation)."""
    from a1_core.messages import parts_from_sample_arrays, raw_sensors_from_parts
    from a1_core.rotations import quat_to_matrix

    rng = np.random.default_rng(4)
    raws = [random_raw(rng) for _ in range(4)]
    samples = [
        (10 * i, raw, quat_to_matrix(raw.imu_orientation).T @ raw.base_linear_velocity) for i, raw in enumerate(raws)
    ]
    arrays = sample_arrays(samples)
    back = [raw_sensors_from_parts(p) for p in parts_from_sample_arrays(arrays["stamp_ns"], arrays)]
    for raw, got in zip(raws, back, strict=True):
        for field in ("joint_position", "joint_velocity", "joint_torque", "imu_orientation", "foot_forces"):
            np.testing.assert_array_equal(getattr(got, field), getattr(raw, field), err_msg=field)
        np.testing.assert_allclose(got.base_linear_velocity, raw.base_linear_velocity, atol=1e-12)


def test_ground_truth_feet_pack_to_the_built_message_for_any_touching_links():
    from a1_core.sensors import GroundTruth
    from a1_msgs.msg import GroundTruthFeet
    from a1_ros.ros_io import ground_truth_feet_msg
    from a1_ros.wire import SensorEncoders

    rng = np.random.default_rng(7)
    encoders = SensorEncoders("base_link", "odom")
    for links in ((), ("FL_calf",), ("trunk", "RR_thigh"), ("FL_calf",)):  # the last again: the kept encoder
        truth = GroundTruth(
            stamp=0.0,
            base_position=rng.normal(size=3),
            base_orientation=np.array([0.0, 0.0, 0.0, 1.0]),
            base_linear_velocity=rng.normal(size=3),
            base_angular_velocity=rng.normal(size=3),
            foot_positions=rng.normal(size=(4, 3)),
            foot_velocities=rng.normal(size=(4, 3)),
            foot_contacts=rng.random(4) > 0.5,
            body_ground_contact=bool(links),
            contact_links=links,
        )
        ns = int(rng.integers(0, 10**12))
        packed = deserialize_message(encoders.ground_truth_feet(ns, truth), GroundTruthFeet)
        assert packed == ground_truth_feet_msg(ns, truth)
