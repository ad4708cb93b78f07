import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.poses import InitialPose
from a1_core.rotations import gravity_in_base, quat_to_matrix
from a1_sim.testing import rollout


def roll_pitch(q):
    rot = quat_to_matrix(q)
    return np.arctan2(rot[2, 1], rot[2, 2]), -np.arcsin(np.clip(rot[2, 0], -1, 1))


def test_pd_holds_nominal_stand_for_5_seconds(make_sim):
    sim = make_sim()
    sim.reset(InitialPose())
    for _ in range(int(5.0 * sim.config.control_rate_hz)):
        sim.step(cv.NOMINAL_POSE)
        gt = sim.ground_truth()
        roll, pitch = roll_pitch(gt.base_orientation)
        assert 0.25 <= gt.base_position[2] <= 0.32
        assert abs(np.degrees(roll)) < 3 and abs(np.degrees(pitch)) < 3
    assert sim.time == pytest.approx(5.0)
    assert gt.foot_contacts.all() and not gt.body_ground_contact


def test_torques_are_clamped_and_sensors_are_sane(make_sim):
    sim = make_sim()
    sim.reset(InitialPose())
    far = cv.NOMINAL_POSE.copy()
    far[2] = cv.JOINT_LOWER[2]
    sim.step(far)
    raw = sim.read_sensors()
    assert np.all(np.abs(raw.joint_torque) <= 33.5 + 1e-9)
    assert raw.imu_orientation.shape == (4,) and raw.foot_forces.shape == (4, 3)
    sim.reset(InitialPose())
    sim.step(cv.NOMINAL_POSE)
    raw = sim.read_sensors()
    # standing still: the accelerometer reads +g along base z, feet carry the weight
    assert raw.imu_linear_acceleration[2] == pytest.approx(9.81, abs=1.0)
    assert np.linalg.norm(raw.foot_forces, axis=1).sum() == pytest.approx(sim.total_mass * 9.81, rel=0.15)


def test_upside_down_gravity_vector(make_sim):
    sim = make_sim()
    sim.reset(InitialPose(height=0.3, roll=np.pi, joints=cv.NOMINAL_POSE))
    np.testing.assert_allclose(gravity_in_base(sim.read_sensors().imu_orientation), [0, 0, 1], atol=0.02)
    sim.reset(InitialPose())
    np.testing.assert_allclose(gravity_in_base(sim.read_sensors().imu_orientation), [0, 0, -1], atol=0.01)


def test_reset_to_pose_has_zero_velocity_and_given_joints(make_sim):
    sim = make_sim(settle_time=0.0)
    pose = InitialPose(
        height=0.4,
        roll=0.3,
        pitch=-0.2,
        joints=cv.leg_pose((0.1, -1.0, 1.2), (0, -0.5, 1.0), (0, -0.8, 2.0), (-0.2, -0.7, 1.5)),
    )
    sim.reset(pose)
    raw = sim.read_sensors()
    np.testing.assert_allclose(raw.joint_position, pose.joints, atol=1e-9)
    np.testing.assert_allclose(raw.joint_velocity, 0.0, atol=1e-9)
    gt = sim.ground_truth()
    assert gt.base_position[2] == pytest.approx(0.4)
    np.testing.assert_allclose(roll_pitch(gt.base_orientation), (0.3, -0.2), atol=1e-9)


SCENARIOS = {
    "flat": {},
    "rough": {"scenario": "rough"},
    "rubble": {"scenario": "rubble"},
    "rubble_narrow": {"scenario": "rubble", "rubble_area": [0.8, 0.5]},
    "box_side": {"box_attack": {"enabled": True, "time": 0.2, "direction": "right"}},
    "box_above": {"box_attack": {"enabled": True, "time": 0.2, "direction": "above"}},
    "heavy": {"mass_scale": 1.1},
    "soft_kp": {"kp_scale": 0.9},
    "noise": {"noise": {"enabled": True}},
}


@pytest.mark.parametrize(
    "name",
    # 200 loose cubes make rubble several seconds per run: in the full suite only
    [pytest.param(n, marks=pytest.mark.slow) if n.startswith("rubble") else n for n in SCENARIOS],
)
def test_scenarios_build_and_are_deterministic(make_sim, name):
    targets = cv.NOMINAL_POSE + 0.1 * np.sin(np.arange(12))
    runs = []
    sensors = []
    for _ in range(2):
        sim = make_sim(seed=5, **SCENARIOS[name])
        sim.reset(InitialPose())
        runs.append(rollout(sim, 15, targets))
        raw = sim.read_sensors()
        sensors.append(np.concatenate([raw.joint_position, raw.imu_angular_velocity, raw.foot_forces.ravel()]))
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(sensors[0], sensors[1])


def _ground_height(sim, x: float, y: float) -> float:
    hit = sim._client.rayTest([x, y, 1.0], [x, y, -1.0])[0]
    assert hit[0] in sim.ground_ids
    return hit[3][2]


def test_seeds_change_terrain_and_cells_have_flat_tops(make_sim):
    a = make_sim(seed=1, scenario="rough")
    b = make_sim(seed=2, scenario="rough")
    assert len(a.ground_ids) == 2  # the plane and one heightfield patch
    # a cell 1 m from the robot, sampled at two points of its flat top, 2 cm apart
    top_a = [_ground_height(a, 1.04 + dx, 1.04) for dx in (0.0, 0.02)]
    top_b = _ground_height(b, 1.04, 1.04)
    assert top_a[0] == pytest.approx(top_a[1], abs=1e-6) and 0.0 <= top_a[0] <= 0.03
    assert top_a[0] != pytest.approx(top_b, abs=1e-6)
    heights = [_ground_height(a, x, -1.5) for x in np.arange(-1.45, 1.5, 0.1)]
    assert 0.0 <= min(heights) < max(heights) <= 0.03 and max(heights) - min(heights) > 0.015
    assert _ground_height(a, 4.0, 4.0) == pytest.approx(0.0, abs=1e-9)  # the plane beyond the 6.4 m patch


def test_rubble_has_200_cubes_in_area(make_sim):
    sim = make_sim(scenario="rubble", rubble_area=[0.8, 0.5])
    cubes = sim.ground_ids[1:]
    assert len(cubes) == 200
    xyz = np.array([sim._client.getBasePositionAndOrientation(b)[0] for b in cubes])
    inside = (np.abs(xyz[:, 0]) <= 0.43) & (np.abs(xyz[:, 1]) <= 0.28)
    assert inside.mean() >= 0.9  # a few tumble off the pile's edge while it settles
    assert xyz[:, 2].max() > 0.03  # piled, not a single layer


@pytest.mark.parametrize("direction", ["right", "above"])
def test_box_attack_changes_base_velocity(make_sim, direction):
    results = []
    for enabled in (False, True):
        sim = make_sim(box_attack={"enabled": enabled, "time": 0.1, "direction": direction})
        sim.reset(InitialPose())
        peak = 0.0
        for _ in range(10):
            sim.step(cv.NOMINAL_POSE)
            gt = sim.ground_truth()
            peak = max(peak, float(np.linalg.norm(gt.base_linear_velocity)))
        results.append(peak)
    assert results[0] < 0.1
    assert results[1] > 0.3 + results[0]


def test_mass_scale_changes_mass(make_sim):
    assert make_sim(mass_scale=1.1).total_mass == pytest.approx(make_sim().total_mass * 1.1)


def test_bad_settings_are_rejected():
    from a1_sim.config import SimConfig

    with pytest.raises(ValueError, match="unknown scenario"):
        SimConfig(scenario="lava")
    with pytest.raises(ValueError, match="unknown simulator settings"):
        SimConfig.from_dict({"kpp": 1})
    with pytest.raises(ValueError, match="whole multiple"):
        SimConfig(control_rate_hz=33.0)


def test_a_reset_on_rough_terrain_starts_above_the_cells(make_sim):
    for seed in range(3):
        sim = make_sim(seed=seed, scenario="rough")
        sim.reset(InitialPose())
        assert not sim.ground_truth().body_ground_contact  # no leg starts inside a cell


def test_an_unknown_scenario_is_refused_with_the_known_ones_named():
    from a1_sim.config import SCENARIOS, SimConfig

    assert {"flat", "rough", "rubble"} <= set(SCENARIOS)
    with pytest.raises(ValueError, match="unknown scenario 'gravel'; choose one of flat, rough, rubble"):
        SimConfig(scenario="gravel")


def test_ground_truth_feet_are_those_of_the_current_joint_angles(make_sim):
    """PyBullet caches link poses from before the last physics tick; ground truth must not lag the joints."""
    from a1_core.kinematics import foot_positions_base
    from a1_core.rotations import quat_to_matrix

    sim = make_sim(seed=0)
    sim.reset()
    rng = np.random.default_rng(0)
    for _ in range(40):  # legs swinging
        sim.step(cv.NOMINAL_POSE + rng.uniform(-0.3, 0.3, 12))
    truth, raw = sim.ground_truth(), sim.read_sensors()
    from_joints = foot_positions_base(raw.joint_position) @ quat_to_matrix(truth.base_orientation).T
    np.testing.assert_allclose(truth.foot_positions, from_joints + truth.base_position, atol=1e-9)
    frames = sim.link_frames()
    for leg, name in enumerate(cv.LEG_NAMES):
        np.testing.assert_allclose(frames[f"{name}_toe"][0], truth.foot_positions[leg], atol=1e-9)
