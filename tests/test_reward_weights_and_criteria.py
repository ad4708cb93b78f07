"""The project reward's weight table against the paper's, each term's value on a state worked out by hand, and the
success criteria at their edges (trot: 0.4 m/s, heading within 15 deg, no fall; recovery: a lasting stand within
3 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from a1_core.sensors import GroundTruth
from a1_core.tasks import get_task

from training.evaluate import case_success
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


def test_the_recovery_criterion_at_its_edges():
    recovery = get_task("recovery")

    def ok(time_to_stand: float) -> bool:
        return case_success(recovery, {"time_to_stand": time_to_stand}, down=False)

    assert ok(3.0) and ok(0.5)  # a lasting stand that starts within 3 s
    assert not ok(3.01)
    assert not ok(math.inf)  # never stood (or never for good)
    assert not ok(math.nan)
