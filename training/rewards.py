"""The paper's reward terms and per-task weights.

Continuous terms are radial basis functions r = exp(alpha * ||x_hat - x||^2) with the paper's
alphas (each alpha = ln(0.01) / sigma^2: the term falls to 0.01 at an error of sigma). Discrete
terms are 0 or 1. The weights of each task sum to 1, so a step's reward lies in [0, 1]; the gait
weights put 0.476 on the reference foot contact, as the paper does. The weight split follows the
authors' released configuration, normalised; see training/README.md for the derivation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from a1_core import convention as cv
from a1_core.rotations import gravity_in_base, yaw_matrix, yaw_of
from a1_core.sensors import GroundTruth, RawSensors
from a1_core.tasks import TaskSpec, fallen, for_kind, reference_contact

ALPHA = {
    "orientation": -2.35,
    "height": -51.16,
    "base_linear_velocity": -18.42,
    "joint_torque": -0.004,
    "joint_velocity": -0.032,
    "symmetric_foot_placement": -51.16,
    "swing_stance": -460.50,
    "yaw_velocity": -7.47,
}
SYMMETRIC_FEET_XY = np.array([[0.18, 0.13], [0.18, -0.13], [-0.18, 0.13], [-0.18, -0.13]])  # FL FR RL RR

WEIGHTS: dict[str, dict[str, float]] = {
    "recovery": {
        "orientation": 0.189,
        "height": 0.189,
        "base_linear_velocity": 0.114,
        "joint_torque": 0.076,
        "joint_velocity": 0.076,
        "symmetric_foot_placement": 0.189,
        "body_ground_contact": 0.083,
        "foot_ground_contact": 0.084,
    },
    "gait": {
        "orientation": 0.068,
        "height": 0.068,
        "base_linear_velocity": 0.170,
        "joint_torque": 0.017,
        "joint_velocity": 0.017,
        "symmetric_foot_placement": 0.034,
        "swing_stance": 0.034,
        "yaw_velocity": 0.068,
        "body_ground_contact": 0.048,
        "reference_foot_contact": 0.476,
    },
}


def rbf(alpha: float, error: np.ndarray | float) -> float:
    squared = float(error) ** 2 if np.ndim(error) == 0 else float(np.dot(np.ravel(error), np.ravel(error)))
    return math.exp(alpha * squared)


@dataclass
class StepContext:
    """What the reward of one control step needs: sensors, truth, time."""

    raw: RawSensors
    truth: GroundTruth
    foot_velocities: np.ndarray  # [4, 3] world frame
    step: int  # control step counter k after this step
    gait_period: float
    control_rate_hz: float
    reference_yaw: float | None = None  # the velocity term's frame: None = the current heading


def heading_velocity(truth: GroundTruth, reference_yaw: float | None = None) -> np.ndarray:
    """Base linear velocity in a yaw-only frame: x forward, y left, z up; m/s. The frame is the current
    heading, or the heading `reference_yaw` (rad, e.g. the episode's first) when given: measured there, a
    gait that slowly turns loses velocity reward, which in the current heading it never would."""
    yaw = yaw_of(truth.base_orientation) if reference_yaw is None else reference_yaw
    return yaw_matrix(yaw).T @ truth.base_linear_velocity


def velocity_term(task: TaskSpec, velocity: np.ndarray, desired: float | None = None) -> np.ndarray:
    """The base-linear-velocity RBF for heading-frame velocities [..., 3] and a desired forward speed.

    Vectorised, so the learner can relabel a sampled batch for another desired speed (the velocity
    curriculum); `desired` defaults to the task's own.
    """
    velocity = np.asarray(velocity, dtype=np.float64)
    target = task.desired_velocity if desired is None else desired
    forward_error = target - velocity[..., 0]
    if task.one_sided:
        forward_error = np.maximum(forward_error, 0.0)
    squared = forward_error**2 + velocity[..., 1] ** 2 + velocity[..., 2] ** 2
    return np.exp(ALPHA["base_linear_velocity"] * squared)


def relabel_velocity(task: TaskSpec, reward: np.ndarray, velocity: np.ndarray, desired: float) -> np.ndarray:
    """Rewards as if the task's desired forward speed were `desired` (all other terms unchanged)."""
    weight = _kind(task).project_weights["base_linear_velocity"]
    return reward + weight * (velocity_term(task, velocity, desired) - velocity_term(task, velocity))


def feet_in_heading_frame(truth: GroundTruth) -> np.ndarray:
    """(4, 3) foot positions relative to the base, in the yaw-only heading frame: where the placement terms
    (project and paper) look for the feet under the hips."""
    heading = yaw_matrix(yaw_of(truth.base_orientation))
    return (heading.T @ (truth.foot_positions - truth.base_position).T).T


def reward_terms(task: TaskSpec, ctx: StepContext) -> dict[str, float]:
    """Every term's value in [0, 1] (before weighting)."""
    truth = ctx.truth
    velocity = heading_velocity(truth, ctx.reference_yaw)
    feet_rel = feet_in_heading_frame(truth)
    height_error = max(task.desired_height - truth.base_position[2], 0.0)  # only too low is penalised
    terms = {
        "orientation": rbf(ALPHA["orientation"], gravity_in_base(truth.base_orientation) - np.array([0.0, 0.0, -1.0])),
        "height": rbf(ALPHA["height"], height_error),
        "base_linear_velocity": float(velocity_term(task, velocity)),
        "joint_torque": rbf(ALPHA["joint_torque"], np.sqrt(np.mean(np.square(ctx.raw.joint_torque)))),
        "joint_velocity": rbf(ALPHA["joint_velocity"], np.sqrt(np.mean(np.square(ctx.raw.joint_velocity)))),
        "body_ground_contact": 0.0 if truth.body_ground_contact else 1.0,
    }
    return terms | _kind(task).project_terms(task, ctx, terms, feet_rel)


def _recovery_terms(task: TaskSpec, ctx: StepContext, shared: dict[str, float], feet_rel: np.ndarray) -> dict:
    """Self-righting's own project terms: feet under the hips (counted only when upright and high), a foot down."""
    placement = rbf(ALPHA["symmetric_foot_placement"], feet_rel[:, :2] - SYMMETRIC_FEET_XY)
    return {
        "symmetric_foot_placement": placement * shared["orientation"] * shared["height"],
        "foot_ground_contact": 1.0 if ctx.truth.foot_contacts.any() else 0.0,
    }


def _gait_terms(task: TaskSpec, ctx: StepContext, shared: dict[str, float], feet_rel: np.ndarray) -> dict:
    """A gait's own project terms: feet centred under the base, swing height, yaw rate, the reference contacts."""
    truth = ctx.truth
    swing_error = truth.foot_positions[:, 2] - task.swing_height
    if task.one_sided:
        swing_error = np.minimum(swing_error, 0.0)
    speed = np.sqrt(np.square(ctx.foot_velocities[:, :2]).sum(1))
    phi = _gait_phase(ctx)
    wanted = reference_contact(_schedule(task), phi)
    return {
        "symmetric_foot_placement": rbf(ALPHA["symmetric_foot_placement"], feet_rel[:, :2].mean(axis=0)),
        "swing_stance": float(np.exp(ALPHA["swing_stance"] * np.square(swing_error * speed)).mean()),
        "yaw_velocity": rbf(ALPHA["yaw_velocity"], truth.base_angular_velocity[2]),
        "reference_foot_contact": 1.0 if np.array_equal(wanted, truth.foot_contacts) else 0.0,
    }


def _gait_phase(ctx: StepContext) -> float:
    """The gait phase in [0, 1) at the step, from the estimator's step count and the gait period."""
    steps_per_cycle = ctx.gait_period * ctx.control_rate_hz
    return (ctx.step % steps_per_cycle) / steps_per_cycle


def _schedule(task: TaskSpec) -> str:
    if task.gait is None:
        raise ValueError(f"task '{task.name}' has no contact schedule")
    return task.gait


def task_reward(task: TaskSpec, ctx: StepContext) -> tuple[float, dict[str, float]]:
    terms = reward_terms(task, ctx)
    weights = _kind(task).project_weights
    return float(sum(weights[name] * terms[name] for name in weights)), terms


# ------------------------------------------------------------------------------------------------
# The authors' published reward (their trotting and stand-up environments), for `--recipe paper`.
# phi(e) = exp(ln(0.01) (e / c)^2): 0.01 at an error of c. Gaits: 0.5 task + 0.5 imitation, task =
# (10/28) sum(w phi) + 1 while not fallen, imitation = 10 on the reference contact pattern. Recovery:
# (10/22) sum(w phi) + 1 with at least two feet on the ground + 1 while not fallen, no imitation.
LN_001 = math.log(0.01)
PAPER_SCALE = {"velocity_gait": 0.25, "velocity_recovery": 1.0, "base_over_feet": 0.3, "height": 0.3}
PAPER_SCALE |= {"yaw_rate": 0.785, "orientation": 1.4, "foot_placement": 0.3}
PAPER_GAIT_WEIGHTS = {"velocity_x": 8.0, "velocity_y": 1.0, "velocity_z": 1.0, "base_over_feet": 2.0}
PAPER_GAIT_WEIGHTS |= {"height": 4.0, "yaw_rate": 4.0, "orientation": 4.0, "joint_velocity": 1.0}
PAPER_GAIT_WEIGHTS |= {"joint_torque": 1.0, "swing": 2.0}  # swing: 0.5 for each of the four feet
PAPER_RECOVERY_WEIGHTS = {"velocity_x": 1.0, "velocity_y": 1.0, "velocity_z": 1.0, "height": 5.0}
PAPER_RECOVERY_WEIGHTS |= {"foot_placement": 5.0, "orientation": 5.0, "joint_velocity": 2.0, "joint_torque": 2.0}
PAPER_SWING_HEIGHT = 0.1  # m


def phi(error: float, scale: float) -> float:
    """The authors' radial basis: exp(ln(0.01) (error / scale)^2)."""
    return math.exp(LN_001 * (error / scale) ** 2)


def paper_reward_terms(task: TaskSpec, ctx: StepContext, velocity_sigma: float | None = None) -> dict[str, float]:
    """Every term of the authors' reward, each in [0, 1] (the imitation and bonus terms 0 or 1).
    `velocity_sigma`: the gait velocity terms' scale (default the authors' code's 0.25 m/s; the paper's
    text has 0.5, see docs/velocity_term)."""
    truth = ctx.truth
    gravity_error = float(np.linalg.norm(np.array([0.0, 0.0, -1.0]) - gravity_in_base(truth.base_orientation)))
    normalised_speed = float(np.mean(np.square(ctx.raw.joint_velocity / cv.MAX_JOINT_VELOCITY)))
    normalised_torque = float(np.mean(np.square(ctx.raw.joint_torque / cv.MAX_TORQUE)))
    height_error = max(task.desired_height - float(truth.base_position[2]), 0.0)
    terms = {
        "height": phi(height_error, PAPER_SCALE["height"]),
        "orientation": phi(gravity_error, PAPER_SCALE["orientation"]),
        "joint_velocity": math.exp(LN_001 * normalised_speed),
        "joint_torque": math.exp(LN_001 * normalised_torque),
        "not_fallen": 0.0 if fallen(truth) else 1.0,
    }
    return terms | _kind(task).paper_terms(task, ctx, terms, velocity_sigma)


def _paper_recovery_terms(task: TaskSpec, ctx: StepContext, shared: dict[str, float], sigma: float | None) -> dict:
    """The stand-up environment's own terms: backward speed only, feet under the hips, two feet down."""
    truth = ctx.truth
    yaw = yaw_matrix(yaw_of(truth.base_orientation))
    velocity = yaw.T @ truth.base_linear_velocity
    scale = PAPER_SCALE["velocity_recovery"]
    feet = feet_in_heading_frame(truth)[:, :2]
    placement = float(np.linalg.norm(feet - SYMMETRIC_FEET_XY))
    return {
        "velocity_x": phi(max(-float(velocity[0]), 0.0), scale),  # only moving backwards is penalised
        "velocity_y": phi(float(velocity[1]), scale),
        "velocity_z": phi(float(velocity[2]), scale),
        "foot_placement": phi(placement, PAPER_SCALE["foot_placement"]) * shared["orientation"] * shared["height"],
        "feet_down": 1.0 if int(np.count_nonzero(truth.foot_contacts)) >= 2 else 0.0,
    }


def _paper_gait_terms(task: TaskSpec, ctx: StepContext, shared: dict[str, float], sigma: float | None) -> dict:
    """The trotting environment's own terms: velocity per axis, base over the feet, yaw rate, swing, imitation.
    The velocity is in the current heading (the authors'), or in the episode's first with `ctx.reference_yaw`
    (`--velocity-frame initial`, a deviation): there a gait that turns away loses forward and gains lateral error."""
    truth = ctx.truth
    velocity = heading_velocity(truth, ctx.reference_yaw)
    scale = PAPER_SCALE["velocity_gait"] if sigma is None else sigma
    over_feet = float(np.linalg.norm(truth.base_position[:2] - truth.foot_positions[:, :2].mean(axis=0)))
    foot_speed = np.sqrt(np.square(ctx.foot_velocities[:, :2]).sum(axis=1))
    swing_error = (truth.foot_positions[:, 2] - PAPER_SWING_HEIGHT) / PAPER_SWING_HEIGHT * foot_speed
    phase = _gait_phase(ctx)
    return {
        "velocity_x": phi(task.desired_velocity - float(velocity[0]), scale),
        "velocity_y": phi(float(velocity[1]), scale),
        "velocity_z": phi(float(velocity[2]), scale),
        "base_over_feet": phi(over_feet, PAPER_SCALE["base_over_feet"]),
        "yaw_rate": phi(float(truth.base_angular_velocity[2]), PAPER_SCALE["yaw_rate"]),
        "swing": float(np.mean(np.exp(LN_001 * np.square(swing_error)))),
        "imitation": 1.0 if np.array_equal(reference_contact(_schedule(task), phase), truth.foot_contacts) else 0.0,
    }


def _paper_recovery_total(terms: dict[str, float]) -> float:
    weighted = sum(w * terms[name] for name, w in PAPER_RECOVERY_WEIGHTS.items())
    return 10.0 / 22.0 * weighted + terms["feet_down"] + terms["not_fallen"]


def _paper_gait_total(terms: dict[str, float]) -> float:
    weighted = sum(w * terms[name] for name, w in PAPER_GAIT_WEIGHTS.items())
    task_part = 10.0 / 28.0 * weighted + terms["not_fallen"]
    return 0.5 * task_part + 0.5 * 10.0 * terms["imitation"]


def paper_reward(
    task: TaskSpec, ctx: StepContext, velocity_sigma: float | None = None
) -> tuple[float, dict[str, float]]:
    """The authors' reward of one step (before their 0.1 replay scale): gaits in [0, 10.5], recovery in [0, 12]."""
    terms = paper_reward_terms(task, ctx, velocity_sigma)
    return _kind(task).paper_total(terms), terms


@dataclass(frozen=True)
class KindReward:
    """A task kind's part of both rewards: the project reward's weights and own terms, the authors' own terms and
    how they add up. The terms every kind shares are computed once, in reward_terms and paper_reward_terms."""

    project_weights: dict[str, float]
    project_terms: Callable[[TaskSpec, StepContext, dict[str, float], np.ndarray], dict[str, float]]
    paper_terms: Callable[[TaskSpec, StepContext, dict[str, float], float | None], dict[str, float]]
    paper_total: Callable[[dict[str, float]], float]


REWARDS_BY_KIND: dict[str, KindReward] = {  # one entry per a1_core.tasks.TASK_KINDS
    "gait": KindReward(WEIGHTS["gait"], _gait_terms, _paper_gait_terms, _paper_gait_total),
    "recovery": KindReward(WEIGHTS["recovery"], _recovery_terms, _paper_recovery_terms, _paper_recovery_total),
}


def _kind(task: TaskSpec) -> KindReward:
    return for_kind(REWARDS_BY_KIND, task, "training.rewards.REWARDS_BY_KIND")


# the rewards a run may train on, by name (RunConfig.reward): the project's weighted terms, or the authors'
# published reward; each takes the velocity terms' scale (the project reward has its own and ignores it)
REWARDS: dict[str, Callable[[TaskSpec, StepContext, float | None], tuple[float, dict[str, float]]]] = {
    "project": lambda task, ctx, velocity_sigma: task_reward(task, ctx),
    "paper": paper_reward,
}
