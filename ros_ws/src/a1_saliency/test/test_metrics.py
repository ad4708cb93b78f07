import numpy as np
import pytest
from a1_core.rotations import quat_from_rpy
from a1_saliency.metrics import FOOT_TARGETS_XY, Trajectory, key_ratio, task_metrics


def straight_walk(speed: float, n: int = 251, height: float = 0.3) -> Trajectory:
    t = np.arange(n) * 0.04
    pos = np.stack([speed * t, np.zeros(n), np.full(n, height)], axis=1)
    orn = np.tile(quat_from_rpy(0, 0, 0), (n, 1))
    vel = np.tile([speed, 0.0, 0.0], (n, 1))
    feet = pos[:, None, :] + np.array([[x, y, -height] for x, y in FOOT_TARGETS_XY])[None]
    return Trajectory(pos, orn, vel, feet, np.full((n, 12), 3.35), 0.04)


def test_gait_metrics_of_a_perfect_walk():
    m = task_metrics(straight_walk(0.5), "trot")
    assert m["s_v"] == pytest.approx(1.0) and m["s_psi"] == pytest.approx(1.0)
    assert m["s_h"] == pytest.approx(1.0) and m["s_phi"] == pytest.approx(1.0)
    assert m["s_tau"] == pytest.approx(0.9)
    assert m["overall"] == pytest.approx((0.9 + 4) / 5)
    assert task_metrics(straight_walk(1.5), "trot")["s_v"] == 1.0  # not rewarded above V_hat
    slow = task_metrics(straight_walk(0.25, height=0.15), "trot")
    assert slow["s_v"] == pytest.approx(0.5) and slow["s_h"] == pytest.approx(0.5)
    backwards = task_metrics(straight_walk(-0.5), "trot")
    assert backwards["s_psi"] == pytest.approx(0.0) and backwards["s_v"] == 0.0


def test_recovery_metrics():
    n = 101
    pos = np.tile([0.0, 0.0, 0.3], (n, 1))
    pos[:25, 2] = 0.07  # on its back for the first second
    orn = np.array([quat_from_rpy(np.pi if k < 25 else 0.0, 0, 0) for k in range(n)])
    feet = pos[:, None, :] + np.array([[x, y, -0.3] for x, y in FOOT_TARGETS_XY])[None]
    traj = Trajectory(pos, orn, np.zeros((n, 3)), feet, np.zeros((n, 12)), 0.04)
    m = task_metrics(traj, "recovery")
    assert m["time_to_stand"] == pytest.approx(1.0)
    assert m["s_r"] == pytest.approx(1 - 1.0 / 4.0)
    assert m["s_f"] == pytest.approx(1.0) and m["s_hN"] == 1.0 and m["s_phiN"] == pytest.approx(1.0)
    assert m["s_tau"] == 1.0


def test_s_key_is_the_mean_of_the_per_metric_ratios_of_two_different_results():
    """The paper's s_key: mean over the task's five metrics of key / full, worked by hand."""
    full = {"s_tau": 0.8, "s_v": 1.0, "s_psi": 0.5, "s_h": 0.9, "s_phi": 0.4, "overall": 0.72}
    key = {"s_tau": 0.6, "s_v": 0.9, "s_psi": 0.5, "s_h": 0.45, "s_phi": 0.6, "overall": 0.61}
    # 0.6/0.8 = 0.75, 0.9/1.0 = 0.9, 0.5/0.5 = 1.0, 0.45/0.9 = 0.5, 0.6/0.4 = 1.5 -> mean 4.65 / 5 = 0.93
    assert key_ratio(key, full, "trot") == pytest.approx(0.93)
    assert key_ratio(key, full, "trot") != pytest.approx(key["overall"] / full["overall"])  # not the overall ratio
    recovery_full = {"s_tau": 1.0, "s_r": 0.5, "s_f": 0.8, "s_hN": 0.0, "s_phiN": 1.0}
    recovery_key = {"s_tau": 0.5, "s_r": 0.25, "s_f": 0.8, "s_hN": 0.3, "s_phiN": 0.9}
    # s_hN is skipped (full is 0): (0.5 + 0.5 + 1.0 + 0.9) / 4 = 0.725
    assert key_ratio(recovery_key, recovery_full, "recovery") == pytest.approx(0.725)


def test_nan_trajectory_is_rejected():
    traj = straight_walk(0.5)
    pos = traj.base_position.copy()
    pos[3, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        Trajectory(pos, traj.base_orientation, traj.base_linear_velocity, traj.foot_positions, traj.joint_torque, 0.04)


def _recovery_trajectory(standing: np.ndarray) -> Trajectory:
    """Upright at 0.3 m where `standing` is True, on its back at 0.07 m elsewhere; 0.04 s steps."""
    n = len(standing)
    pos = np.tile([0.0, 0.0, 0.3], (n, 1))
    pos[~standing, 2] = 0.07
    orn = np.array([quat_from_rpy(0.0 if up else np.pi, 0, 0) for up in standing])
    feet = pos[:, None, :] + np.array([[x, y, -0.3] for x, y in FOOT_TARGETS_XY])[None]
    return Trajectory(pos, orn, np.zeros((n, 3)), feet, np.zeros((n, 12)), 0.04)


def test_a_stand_counts_only_once_it_lasts_to_the_end_of_the_episode():
    standing = np.zeros(101, dtype=bool)
    standing[12:20] = True  # up for a moment at 0.48 s, then down again
    standing[50:] = True  # up at 2.0 s and for good
    m = task_metrics(_recovery_trajectory(standing), "recovery")
    assert m["time_to_stand"] == pytest.approx(2.0)
    assert m["s_r"] == pytest.approx(1 - 2.0 / 4.0)
    standing[90:] = False  # stands at 2.0 s but falls again at 3.6 s: never stands for good
    m = task_metrics(_recovery_trajectory(standing), "recovery")
    assert np.isnan(m["time_to_stand"]) and m["s_r"] == 0.0


def _walk(velocity_world: np.ndarray, yaw: np.ndarray) -> Trajectory:
    """A trajectory with the given world velocity and heading per step (height 0.3 m, upright)."""
    n = len(yaw)
    pos = np.cumsum(velocity_world * 0.04, axis=0) + np.array([0.0, 0.0, 0.3])
    orn = np.array([quat_from_rpy(0, 0, y) for y in yaw])
    feet = pos[:, None, :] + np.array([[x, y, -0.3] for x, y in FOOT_TARGETS_XY])[None]
    return Trajectory(pos, orn, velocity_world, feet, np.full((n, 12), 3.35), 0.04)


def test_s_v_and_s_psi_are_taken_in_the_robot_heading_frame_and_the_initial_heading_is_kept_apart():
    n = 251
    # turning: walking forward at 0.5 m/s in its own heading while the heading turns through 90 deg
    yaw = np.linspace(0.0, np.pi / 2, n)
    turning = task_metrics(_walk(np.stack([0.5 * np.cos(yaw), 0.5 * np.sin(yaw), np.zeros(n)], 1), yaw), "trot")
    assert turning["s_v"] == pytest.approx(1.0) and turning["s_psi"] == pytest.approx(1.0)
    # in the initial heading the same walk averages 0.5 * (2 / pi) forward and cos falls from 1 to 0
    assert turning["s_v_initial"] == pytest.approx(2 / np.pi, abs=0.01)
    assert turning["s_psi_initial"] == pytest.approx((2 / np.pi + 1) / 2, abs=0.01)
    # sideways: heading fixed, walking to its left: no forward speed, velocity at 90 deg to the heading
    side = task_metrics(_walk(np.tile([0.0, 0.5, 0.0], (n, 1)), np.zeros(n)), "trot")
    assert side["s_v"] == 0.0 and side["s_psi"] == pytest.approx(0.5)
    assert side["s_v_initial"] == 0.0 and side["s_psi_initial"] == pytest.approx(0.5)
    assert side["overall"] == pytest.approx(np.mean([side[k] for k in ("s_tau", "s_v", "s_psi", "s_h", "s_phi")]))


def test_a_walk_that_swings_its_heading_either_way_keeps_a_straight_mean_velocity_but_not_a_small_yaw_drift():
    n = 251
    # an S: the heading swings 40 deg left and back, then 40 deg right and back, walking along it at 0.5 m/s
    yaw = np.radians(40.0) * np.sin(np.linspace(0.0, 2 * np.pi, n))
    s_walk = task_metrics(_walk(np.stack([0.5 * np.cos(yaw), 0.5 * np.sin(yaw), np.zeros(n)], 1), yaw), "trot")
    assert s_walk["heading_error_deg"] < 1.0  # the direction of the mean velocity: straight ahead
    assert s_walk["max_yaw_drift_deg"] == pytest.approx(40.0, abs=0.1)
    # a full circle, counted as such (not as 0 deg, where a wrapped angle would put its end)
    circle = np.linspace(0.0, 2 * np.pi, n)
    lap = task_metrics(_walk(np.stack([0.5 * np.cos(circle), 0.5 * np.sin(circle), np.zeros(n)], 1), circle), "trot")
    assert lap["max_yaw_drift_deg"] == pytest.approx(360.0)
