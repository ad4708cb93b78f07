"""The paper's task metrics, each in [0, 1], from ground-truth trajectories.

s_tau = 1 - mean|tau| / 33.5 over joints and steps (all tasks).
Balance recovery: s_r = 1 - T / T_hat (T: time from which the robot stands, height >= 0.22 m and
tilt < 15 deg, until the episode's end: a stand that does not last counts as none; T_hat: the episode
length), s_f = 1 - (1/8) sum |p_f - p_f_hat| / 0.3 over the
final feet (x, y) in the heading frame, s_hN = min(h_N, 0.25) / 0.25, s_phiN = (g_N . [0,0,-1] + 1) / 2.
Gaits: s_v = min(mean V, V_hat) / V_hat (V: forward speed along the robot's heading at each step), s_psi =
(mean cos(v_h, heading) + 1) / 2 (the same frame; `s_v_initial`, `s_psi_initial`: in the initial heading,
extras), s_h = mean min(h, 0.3) / 0.3, s_phi = (mean g . [0,0,-1] + 1) / 2.
Overall = mean of the five; s_key = mean over metrics of s_i,key / s_i,full (against a baseline).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from a1_core.convention import MAX_TORQUE
from a1_core.rotations import quat_to_matrix, yaw_matrix, yaw_of
from a1_core.tasks import GAITS, TASKS, TaskSpec, for_kind

FOOT_TARGETS_XY = np.array([[0.18, 0.13], [0.18, -0.13], [-0.18, 0.13], [-0.18, -0.13]])  # FL FR RL RR
STAND_HEIGHT = 0.22  # m
STAND_TILT = np.radians(15.0)
GAIT_SPEED = {name: TASKS[name].desired_velocity for name in GAITS}  # m/s, each gait's target (its task)
RECOVERY_METRICS = ("s_tau", "s_r", "s_f", "s_hN", "s_phiN")
GAIT_METRICS = ("s_tau", "s_v", "s_psi", "s_h", "s_phi")
# descriptive figures beside the five; the first two are what the trot criterion reads, the third is how far the
# base's yaw strays from its start heading, which a policy that walks an S or an arc keeps out of the first two
GAIT_EXTRAS = ("mean_forward_velocity", "heading_error_deg", "max_yaw_drift_deg")
RECOVERY_EXTRAS = ("time_to_stand",)


def metric_names(task: str) -> tuple[str, ...]:
    """The task's five metrics: its kind's (a gait's or self-righting's)."""
    return kind_metrics(task).names


def extra_metrics(task: str) -> tuple[str, ...]:
    """The descriptive figures reported beside the task's five metrics."""
    return kind_metrics(task).extras


@dataclass
class Trajectory:
    """Ground truth per control step (world frame), torques per step, and the step period."""

    base_position: np.ndarray  # [N, 3]
    base_orientation: np.ndarray  # [N, 4] (x, y, z, w)
    base_linear_velocity: np.ndarray  # [N, 3]
    foot_positions: np.ndarray  # [N, 4, 3]
    joint_torque: np.ndarray  # [M, 12]
    dt: float  # s between rows
    body_ground_contact: np.ndarray | None = None  # [N] bool: a body segment other than a foot on the ground
    joint_position: np.ndarray | None = None  # [N, 12] canonical (rad), for drawing the robot; None if unrecorded

    def __post_init__(self) -> None:
        for name in ("base_position", "base_orientation", "base_linear_velocity", "foot_positions", "joint_torque"):
            values = np.asarray(getattr(self, name), dtype=np.float64)
            if not np.all(np.isfinite(values)):
                raise ValueError(f"non-finite values in the trajectory's {name}")
            setattr(self, name, values)
        if len(self.base_position) < 2:
            raise ValueError("a trajectory needs at least two samples")

    @property
    def gravity(self) -> np.ndarray:
        return np.array([quat_to_matrix(q).T @ np.array([0.0, 0.0, -1.0]) for q in self.base_orientation])


def _clip(value: float) -> float:
    return float(np.clip(value, 0.0, 1.0))


def torque_metric(torque: np.ndarray) -> float:
    return _clip(1.0 - np.mean(np.abs(torque)) / MAX_TORQUE)


def is_standing(height: np.ndarray | float, gravity: np.ndarray) -> np.ndarray:
    """The recovery criterion: base height >= 0.22 m and tilt < 15 deg; `gravity` is the body-frame
    gravity direction ([..., 3]), so the tilt is the angle between it and the body's -z."""
    tilt = np.arccos(np.clip(-np.asarray(gravity)[..., 2], -1.0, 1.0))
    return (np.asarray(height) >= STAND_HEIGHT) & (tilt < STAND_TILT)


def time_to_stand(traj: Trajectory) -> float | None:
    """When the robot stands for good: the start of the standing run that lasts to the episode's end
    (None when the last sample is not standing), so a moment upright before falling again is no stand."""
    standing = is_standing(traj.base_position[:, 2], traj.gravity)
    if not standing[-1]:
        return None
    down = np.flatnonzero(~standing)
    return float((down[-1] + 1 if len(down) else 0) * traj.dt)


def recovery_metrics(traj: Trajectory) -> dict[str, float]:
    duration = (len(traj.base_position) - 1) * traj.dt
    stand = time_to_stand(traj)
    heading = yaw_matrix(yaw_of(traj.base_orientation[-1]))
    feet = (heading.T @ (traj.foot_positions[-1] - traj.base_position[-1]).T).T[:, :2]
    g_final = traj.gravity[-1]
    return {
        "s_tau": torque_metric(traj.joint_torque),
        "s_r": _clip(1.0 - (duration if stand is None else stand) / duration),
        "s_f": _clip(1.0 - np.abs(feet - FOOT_TARGETS_XY).sum() / 8.0 / 0.3),
        "s_hN": _clip(min(traj.base_position[-1, 2], 0.25) / 0.25),
        "s_phiN": _clip((g_final @ np.array([0.0, 0.0, -1.0]) + 1.0) / 2.0),
        "time_to_stand": float("nan") if stand is None else stand,
    }


def gait_metrics(traj: Trajectory, desired_speed: float) -> dict[str, float]:
    """s_v and s_psi in the robot's heading frame at each step, as the paper defines them (forward speed along the
    current heading; the angle between the horizontal velocity and the heading); `s_v_initial` and
    `s_psi_initial` take the episode's initial heading instead (extras, not in `overall`), and so do
    `mean_forward_velocity` and `heading_error_deg`, which the success criterion reads: a policy that turns away
    from where it was sent walks forward in its own frame but not in the task's."""
    heading0 = yaw_matrix(yaw_of(traj.base_orientation[0]))
    desired_dir = heading0[:, 0]  # forward in the initial heading
    v = traj.base_linear_velocity
    horizontal = v[:, :2]
    speed = np.linalg.norm(horizontal, axis=1)
    yaw = np.array([yaw_of(q) for q in traj.base_orientation])
    heading = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)  # each step's forward direction, world xy
    forward_h = np.einsum("ij,ij->i", horizontal, heading)
    forward0 = v @ desired_dir

    def mean_cos(along: np.ndarray) -> float:
        cos = np.divide(along, speed, out=np.zeros_like(speed), where=speed > 1e-9)
        return float(cos.mean())

    g = traj.gravity @ np.array([0.0, 0.0, -1.0])
    return {
        "s_tau": torque_metric(traj.joint_torque),
        "s_v": _clip(min(forward_h.mean(), desired_speed) / desired_speed),
        "s_psi": _clip((mean_cos(forward_h) + 1.0) / 2.0),
        "s_h": _clip(np.mean(np.minimum(traj.base_position[:, 2], 0.3) / 0.3)),
        "s_phi": _clip((g.mean() + 1.0) / 2.0),
        "s_v_initial": _clip(min(forward0.mean(), desired_speed) / desired_speed),
        "s_psi_initial": _clip((mean_cos(horizontal @ desired_dir[:2]) + 1.0) / 2.0),
        "mean_forward_velocity": float(forward0.mean()),
        "heading_error_deg": heading_error_deg(horizontal.mean(0), desired_dir[:2]),
        "max_yaw_drift_deg": max_yaw_drift_deg(yaw),
    }


def max_yaw_drift_deg(yaw: np.ndarray) -> float:
    """The largest turn of the base away from its start heading over the episode (deg, unwrapped: a full circle
    counts as 360): the mean velocity of a robot that swings 40 deg either way can still point straight ahead."""
    turned = np.unwrap(yaw) - yaw[0]
    return float(np.degrees(np.abs(turned).max()))


def heading_error_deg(velocity_xy: np.ndarray, desired_xy: np.ndarray) -> float:
    """Angle between the mean horizontal velocity and the desired direction, in degrees."""
    cross = desired_xy[0] * velocity_xy[1] - desired_xy[1] * velocity_xy[0]
    return float(np.degrees(abs(np.arctan2(cross, desired_xy @ velocity_xy))))


def task_metrics(traj: Trajectory, task: str) -> dict[str, float]:
    """The five metrics of the task, their mean as `overall`, and a few descriptive extras."""
    kind = kind_metrics(task)  # refuses an unknown task
    out = kind.compute(traj, TASKS[task])
    out["overall"] = float(np.mean([out[n] for n in kind.names]))
    return out


@dataclass(frozen=True)
class KindMetrics:
    """A task kind's five metrics (their mean is `overall`), its descriptive extras, and how they are computed."""

    names: tuple[str, ...]
    extras: tuple[str, ...]
    compute: Callable[[Trajectory, TaskSpec], dict[str, float]]
    # what an evaluation states about how the metrics were taken (a gait's s_v and s_psi: the heading frame)
    evaluation_fields: dict[str, str] = field(default_factory=dict)


METRICS_BY_KIND: dict[str, KindMetrics] = {  # one entry per a1_core.tasks.TASK_KINDS
    "gait": KindMetrics(
        GAIT_METRICS,
        GAIT_EXTRAS,
        lambda traj, task: gait_metrics(traj, task.desired_velocity),
        {"gait_frame": "heading"},
    ),
    "recovery": KindMetrics(RECOVERY_METRICS, RECOVERY_EXTRAS, lambda traj, task: recovery_metrics(traj)),
}


def kind_metrics(task: str) -> KindMetrics:
    if task not in TASKS:
        raise ValueError(f"unknown task '{task}'; choose one of {', '.join(TASKS)}")
    return for_kind(METRICS_BY_KIND, TASKS[task], "a1_saliency.metrics.METRICS_BY_KIND")


def key_ratio(key: dict[str, float], full: dict[str, float], task: str) -> float:
    """s_key: mean over the five metrics of s_i,key / s_i,full (metrics where full is 0 are skipped)."""
    names = metric_names(task)
    ratios = [key[n] / full[n] for n in names if full[n] > 0]
    return float(np.mean(ratios)) if ratios else float("nan")
