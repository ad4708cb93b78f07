"""The project reward's weight table against the paper's, each term's value on a state worked out by hand, and the
success criteria at their edges (trot: 0.4 m/s, heading within 15 deg, no fall; recovery: a lasting stand within
3 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from a1_core.sensors import GroundTruth
from a1_core.tasks import get_task

from training.evaluate import case_success, holds_heading
from training.rewards import (
    PAPER_GAIT_WEIGHTS,
    PAPER_RECOVERY_WEIGHTS,
    WEIGHTS,
    StepContext,
    reward_terms,
    task_reward,
)

# The gait weights to three decimals: the paper's 0.476 on the reference contact and 0.170 on velocity (the figures
# issue 19 quotes from it), the rest the authors' released relative weights normalised (checked below)
PAPER_GAIT_TABLE = {
    "reference_foot_contact": 0.476,
    "base_linear_velocity": 0.170,
    "orientation": 0.068,
    "height": 0.068,
    "yaw_velocity": 0.068,
    "symmetric_foot_placement": 0.034,
    "swing_stance": 0.034,
    "joint_torque": 0.017,
    "joint_velocity": 0.017,
    "body_ground_contact": 0.048,
}


def test_the_gait_weights_are_the_papers_table():
    assert WEIGHTS["gait"] == PAPER_GAIT_TABLE
    assert sum(WEIGHTS["gait"].values()) == pytest.approx(1.0, abs=1e-12)


def test_each_weight_is_the_authors_relative_weight_normalised():
    """Gaits: 0.5 x ((10/28) sum(w phi) + 1 alive) + 0.5 x 10 on the contact schedule, at most 10.5; recovery:
    (10/22) sum(w phi) + 1 (feet down) + 1 (alive), at most 12. Each term's share of the best reward, by hand."""
    gait = PAPER_GAIT_WEIGHTS
    velocity = gait["velocity_x"] + gait["velocity_y"] + gait["velocity_z"]
    shares = {
        "reference_foot_contact": 5.0 / 10.5,
        "base_linear_velocity": 0.5 * 10 / 28 * velocity / 10.5,
        "orientation": 0.5 * 10 / 28 * gait["orientation"] / 10.5,
        "height": 0.5 * 10 / 28 * gait["height"] / 10.5,
        "yaw_velocity": 0.5 * 10 / 28 * gait["yaw_rate"] / 10.5,
        "symmetric_foot_placement": 0.5 * 10 / 28 * gait["base_over_feet"] / 10.5,
        "swing_stance": 0.5 * 10 / 28 * gait["swing"] / 10.5,
        "joint_torque": 0.5 * 10 / 28 * gait["joint_torque"] / 10.5,
        "joint_velocity": 0.5 * 10 / 28 * gait["joint_velocity"] / 10.5,
        "body_ground_contact": 0.5 / 10.5,
    }
    for name, share in shares.items():
        assert WEIGHTS["gait"][name] == pytest.approx(share, abs=5e-4), name
    rec = PAPER_RECOVERY_WEIGHTS
    shares = {
        "base_linear_velocity": 10 / 22 * (rec["velocity_x"] + rec["velocity_y"] + rec["velocity_z"]) / 12,
        "height": 10 / 22 * rec["height"] / 12,
        "orientation": 10 / 22 * rec["orientation"] / 12,
        "symmetric_foot_placement": 10 / 22 * rec["foot_placement"] / 12,
        "joint_velocity": 10 / 22 * rec["joint_velocity"] / 12,
        "joint_torque": 10 / 22 * rec["joint_torque"] / 12,
        "foot_ground_contact": 1 / 12,
        "body_ground_contact": 1 / 12,
    }
    for name, share in shares.items():  # 0.083 and 0.084 for the two 1/12 shares, so the table sums to 1
        assert WEIGHTS["recovery"][name] == pytest.approx(share, abs=1e-3), name
    assert sum(WEIGHTS["recovery"].values()) == pytest.approx(1.0, abs=1e-12)


class _Raw:
    joint_velocity = np.full(12, 3.0)  # rad/s: RMS 3
    joint_torque = np.full(12, 2.0)  # N m: RMS 2


def _trotting_state() -> StepContext:
    """Level, 5 cm below the trot's 0.3 m, 0.3 m/s forward and 0.1 m/s sideways, turning at 0.2 rad/s, all four
    feet down 2 cm high under the base's centre, each moving at 0.5 m/s: every term away from its best."""
    feet = np.array([[0.18, 0.13, 0.02], [0.18, -0.13, 0.02], [-0.18, 0.13, 0.02], [-0.18, -0.13, 0.02]])
    truth = GroundTruth(
        stamp=0.0,
        base_position=np.array([0.0, 0.0, 0.25]),
        base_orientation=np.array([0.0, 0.0, 0.0, 1.0]),
        base_linear_velocity=np.array([0.3, 0.1, 0.0]),
        base_angular_velocity=np.array([0.0, 0.0, 0.2]),
        foot_positions=feet,
        foot_velocities=np.tile([0.5, 0.0, 0.0], (4, 1)),
        foot_contacts=np.ones(4, dtype=bool),
        body_ground_contact=False,
    )
    return StepContext(_Raw(), truth, truth.foot_velocities, 0, 0.48, 25.0)  # type: ignore[arg-type]


def test_each_gait_term_on_a_state_worked_out_by_hand():
    trot = get_task("trot")
    assert (trot.desired_velocity, trot.desired_height, trot.swing_height) == (0.5, 0.3, 0.1)
    terms = reward_terms(trot, _trotting_state())
    by_hand = {
        "orientation": 1.0,  # level: gravity straight down in the base frame
        "height": math.exp(-51.16 * 0.05**2),  # 5 cm too low
        "base_linear_velocity": math.exp(-18.42 * (0.2**2 + 0.1**2)),  # 0.2 m/s short, 0.1 m/s sideways
        "joint_torque": math.exp(-0.004 * 2.0**2),
        "joint_velocity": math.exp(-0.032 * 3.0**2),
        "body_ground_contact": 1.0,
        "symmetric_foot_placement": 1.0,  # the feet's centroid under the base
        "swing_stance": math.exp(-460.50 * (0.08 * 0.5) ** 2),  # 8 cm below the swing height, at 0.5 m/s
        "yaw_velocity": math.exp(-7.47 * 0.2**2),
        "reference_foot_contact": 1.0,  # phase 0 of the trot: all four feet down, as scheduled
    }
    assert terms.keys() == by_hand.keys()
    for name, value in by_hand.items():
        assert terms[name] == pytest.approx(value, rel=1e-9), name
    reward, _ = task_reward(trot, _trotting_state())
    assert reward == pytest.approx(sum(PAPER_GAIT_TABLE[n] * v for n, v in by_hand.items()), rel=1e-9)


def test_the_trot_criterion_at_its_edges():
    trot = get_task("trot")

    def ok(speed: float, heading: float, down: bool = False) -> bool:
        return case_success(trot, {"mean_forward_velocity": speed, "heading_error_deg": heading}, down)

    assert ok(0.4, 15.0)  # 80% of 0.5 m/s, heading 15 deg: both edges count
    assert not ok(0.399, 5.0)
    assert not ok(0.6, 15.01)
    assert not ok(0.6, 0.0, down=True)


def test_holding_the_heading_also_bounds_the_base_yaw_over_the_whole_episode():
    trot = get_task("trot")

    def holds(heading: float, drift: float) -> bool:
        metrics = {"mean_forward_velocity": 0.5, "heading_error_deg": heading, "max_yaw_drift_deg": drift}
        return holds_heading(trot, metrics, down=False)

    assert holds(5.0, 15.0)  # the yaw edge counts
    assert not holds(5.0, 40.2)  # an S-walker: the criterion passes it, its base turned 40 deg away
    assert not holds(15.01, 0.0)  # it is the criterion and more, never less
    with pytest.raises(ValueError, match="gait"):
        holds_heading(get_task("recovery"), {"time_to_stand": 1.0}, down=False)


def test_the_recovery_criterion_at_its_edges():
    recovery = get_task("recovery")

    def ok(time_to_stand: float) -> bool:
        return case_success(recovery, {"time_to_stand": time_to_stand}, down=False)

    assert ok(3.0) and ok(0.5)  # a lasting stand that starts within 3 s
    assert not ok(3.01)
    assert not ok(math.inf)  # never stood (or never for good)
    assert not ok(math.nan)


def _recovering_state() -> StepContext:
    """Rolled 0.3 rad, 10 cm below the stand's 0.3 m, drifting back 0.2 m/s, right 0.1 m/s and up 0.05 m/s, the trunk
    touching the ground, two feet down, every foot 2 cm ahead of its symmetric stance spot."""
    roll = 0.3
    base = np.array([0.0, 0.0, 0.2])
    spots = np.array([[0.18, 0.13], [0.18, -0.13], [-0.18, 0.13], [-0.18, -0.13]])
    feet = np.column_stack([spots + [0.02, 0.0], np.zeros(4)]) + [base[0], base[1], 0.0]
    truth = GroundTruth(
        stamp=0.0,
        base_position=base,
        base_orientation=np.array([math.sin(roll / 2), 0.0, 0.0, math.cos(roll / 2)]),
        base_linear_velocity=np.array([-0.2, -0.1, 0.05]),
        base_angular_velocity=np.zeros(3),
        foot_positions=feet,
        foot_velocities=np.zeros((4, 3)),
        foot_contacts=np.array([True, False, False, True]),
        body_ground_contact=True,
    )
    return StepContext(_Raw(), truth, truth.foot_velocities, 0, 0.48, 25.0)  # type: ignore[arg-type]


def test_each_recovery_term_on_a_state_worked_out_by_hand():
    recovery = get_task("recovery")
    assert (recovery.desired_velocity, recovery.desired_height) == (0.0, 0.3)
    tilt = 2 - 2 * math.cos(0.3)  # |gravity in the base frame - straight down|^2 after a 0.3 rad roll
    orientation, height = math.exp(-2.35 * tilt), math.exp(-51.16 * 0.1**2)
    by_hand = {
        "orientation": orientation,
        "height": height,
        "base_linear_velocity": math.exp(-18.42 * (0.2**2 + 0.1**2 + 0.05**2)),  # any motion, either way
        "joint_torque": math.exp(-0.004 * 2.0**2),
        "joint_velocity": math.exp(-0.032 * 3.0**2),
        "body_ground_contact": 0.0,
        "symmetric_foot_placement": math.exp(-51.16 * 4 * 0.02**2) * orientation * height,
        "foot_ground_contact": 1.0,
    }
    terms = reward_terms(recovery, _recovering_state())
    assert terms.keys() == by_hand.keys()
    for name, value in by_hand.items():
        assert terms[name] == pytest.approx(value, rel=1e-9), name
    reward, _ = task_reward(recovery, _recovering_state())
    assert reward == pytest.approx(sum(WEIGHTS["recovery"][n] * v for n, v in by_hand.items()), rel=1e-9)
    forward = _recovering_state()
    forward.truth.base_linear_velocity[0] = 0.2  # the project penalises drifting forward as much as back
    assert reward_terms(recovery, forward)["base_linear_velocity"] == pytest.approx(by_hand["base_linear_velocity"])


def test_each_paper_recovery_term_on_a_state_worked_out_by_hand():
    from training.rewards import paper_reward_terms

    def phi(error: float, scale: float) -> float:
        return math.exp(math.log(0.01) * (error / scale) ** 2)

    orientation, height = phi(math.sqrt(2 - 2 * math.cos(0.3)), 1.4), phi(0.1, 0.3)
    by_hand = {
        "height": height,
        "orientation": orientation,
        "joint_velocity": math.exp(math.log(0.01) * (3.0 / 12.0) ** 2),  # mean over joints of (qdot / qdot_max)^2
        "joint_torque": math.exp(math.log(0.01) * (2.0 / 33.5) ** 2),
        "not_fallen": 0.0,  # the trunk on the ground
        "velocity_x": phi(0.2, 1.0),  # moving backwards is penalised (forwards would not be)
        "velocity_y": phi(0.1, 1.0),
        "velocity_z": phi(0.05, 1.0),
        "foot_placement": phi(math.sqrt(4 * 0.02**2), 0.3) * orientation * height,
        "feet_down": 1.0,  # at least two feet on the ground
    }
    terms = paper_reward_terms(get_task("recovery"), _recovering_state())
    assert terms.keys() == by_hand.keys()
    for name, value in by_hand.items():
        assert terms[name] == pytest.approx(value, rel=1e-9), name
    forward = _recovering_state()
    forward.truth.base_linear_velocity[0] = 0.2  # the authors' term penalises only drifting back
    assert paper_reward_terms(get_task("recovery"), forward)["velocity_x"] == 1.0
