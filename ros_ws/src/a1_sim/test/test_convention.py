import numpy as np
import pybullet
import pytest
from a1_core import convention as cv
from a1_core.kinematics import HIP_OFFSETS, foot_positions_base, leg_points_base
from a1_core.rotations import quat_to_matrix


def test_joint_names_are_canonical_order():
    assert cv.JOINT_NAMES[:3] == ("FL_hip_roll", "FL_hip_pitch", "FL_knee")
    assert cv.JOINT_NAMES[9:] == ("RR_hip_roll", "RR_hip_pitch", "RR_knee")
    assert len(set(cv.JOINT_NAMES)) == 12


def test_round_trip_and_mapping():
    rng = np.random.default_rng(0)
    q = rng.uniform(cv.JOINT_LOWER, cv.JOINT_UPPER)
    np.testing.assert_array_equal(cv.from_urdf(cv.to_urdf(q)), q)
    urdf = cv.to_urdf(q)
    # canonical FL knee (index 2) is the URDF FL_lower_joint (URDF leg 1, index 5), negated
    assert urdf[5] == -q[2]
    # canonical FR hip roll (index 3) is URDF FR_hip_joint (index 0), negated
    assert urdf[0] == -q[3]
    batch = rng.uniform(cv.JOINT_LOWER, cv.JOINT_UPPER, size=(5, 12))
    np.testing.assert_array_equal(cv.from_urdf(cv.to_urdf(batch)), batch)


def test_limits_are_the_negated_urdf_limits(make_sim):
    sim = make_sim()
    c = sim._client
    lower_urdf = np.array([c.getJointInfo(sim.robot, j)[8] for j in sim._urdf_joint_ids])
    upper_urdf = np.array([c.getJointInfo(sim.robot, j)[9] for j in sim._urdf_joint_ids])
    # negation swaps the bounds
    np.testing.assert_allclose(cv.from_urdf(upper_urdf), cv.JOINT_LOWER, atol=1e-6)
    np.testing.assert_allclose(cv.from_urdf(lower_urdf), cv.JOINT_UPPER, atol=1e-6)
    assert np.degrees(cv.JOINT_LOWER[2]) == pytest.approx(52.5)
    assert np.degrees(cv.JOINT_LOWER[1]) == pytest.approx(-240.0)


def test_nominal_stand_puts_feet_under_hips():
    feet = foot_positions_base(cv.NOMINAL_POSE)
    np.testing.assert_allclose(feet[:, 0], HIP_OFFSETS[:, 0], atol=0.005)  # x under the hip joint
    assert np.all(np.sign(feet[:, 1]) == np.array([1, -1, 1, -1]))  # left legs on +y (REP 103)
    np.testing.assert_allclose(feet[:, 2], -0.283, atol=0.005)


def _random_joint_poses(sim, seed: int, count: int):
    """`count` random canonical joint vectors, each set on the simulated robot before it is yielded."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(cv.JOINT_LOWER, cv.JOINT_UPPER)
        for joint_id, angle in zip(sim._urdf_joint_ids, cv.to_urdf(q), strict=True):
            sim._client.resetJointState(sim.robot, joint_id, float(angle))
        yield q


def test_forward_kinematics_matches_pybullet(make_sim):
    sim = make_sim()
    for q in _random_joint_poses(sim, seed=3, count=5):
        gt = sim.ground_truth()
        predicted = (quat_to_matrix(gt.base_orientation) @ foot_positions_base(q).T).T + gt.base_position
        np.testing.assert_allclose(predicted, gt.foot_positions, atol=1e-6)
    assert pybullet.isNumpyEnabled() in (0, 1)


def test_joint_states_carry_the_urdf_joint_names_and_signs_and_parse_back_to_canonical(make_sim):
    """A tool that knows only the URDF (robot_state_publisher, RViz, Foxglove) reads /a1/joint_states as the
    simulator's own joints: each name is a URDF joint and each value that joint's URDF angle, rate and effort."""
    from a1_core.messages import parts_from_messages, raw_sensors_from_parts
    from a1_ros import ros_io

    sim = make_sim()
    c = sim._client
    rng = np.random.default_rng(4)
    q = rng.uniform(cv.JOINT_LOWER, cv.JOINT_UPPER)
    for joint_id, angle in zip(sim._urdf_joint_ids, cv.to_urdf(q), strict=True):
        c.resetJointState(sim.robot, joint_id, float(angle), 0.5)  # every joint turning at 0.5 rad/s (URDF sign)
    raw = sim.read_sensors()
    msg = ros_io.joint_state_msg(0, raw)
    ids = {c.getJointInfo(sim.robot, j)[1].decode(): j for j in range(c.getNumJoints(sim.robot))}
    assert set(msg.name) == set(cv.URDF_JOINT_NAMES)
    for name, position, velocity in zip(msg.name, msg.position, msg.velocity, strict=True):
        angle, rate = c.getJointState(sim.robot, ids[name])[:2]
        assert position == pytest.approx(angle, abs=1e-9) and velocity == pytest.approx(rate, abs=1e-9), name
    parsed = raw_sensors_from_parts(parts_from_messages(msg, ros_io.imu_msg(0, raw), *_contacts_and_odom(raw)))
    np.testing.assert_allclose(parsed.joint_position, raw.joint_position, atol=1e-12)
    np.testing.assert_allclose(parsed.joint_torque, raw.joint_torque, atol=1e-12)
    old = ros_io.joint_state_msg(0, raw)  # bags recorded before: canonical names and signs
    old.name, old.position = list(cv.JOINT_NAMES), raw.joint_position.tolist()
    old.velocity, old.effort = raw.joint_velocity.tolist(), raw.joint_torque.tolist()
    parsed_old = raw_sensors_from_parts(parts_from_messages(old, ros_io.imu_msg(0, raw), *_contacts_and_odom(raw)))
    np.testing.assert_allclose(parsed_old.joint_position, raw.joint_position, atol=1e-12)


def _contacts_and_odom(raw):
    from a1_ros import ros_io

    odom = ros_io.odometry_msg(0, raw.base_position, raw.imu_orientation, raw.base_linear_velocity, np.zeros(3))
    return ros_io.foot_contacts_msg(0, raw, np.zeros(4, bool)), odom


def test_leg_points_are_the_urdf_link_origins(make_sim):
    sim = make_sim()
    for q in _random_joint_poses(sim, seed=5, count=3):
        frames = sim.link_frames()
        base_position, base_orientation = frames["trunk"]
        rotation = quat_to_matrix(base_orientation)
        points = leg_points_base(q)
        for leg, name in enumerate(cv.LEG_NAMES):
            for k, link in enumerate(("hip", "upper", "lower", "toe")):
                expected = rotation.T @ (frames[f"{name}_{link}"][0] - base_position)
                np.testing.assert_allclose(points[leg, k], expected, atol=1e-6, err_msg=f"{name}_{link}")
