"""A start pose the simulator cannot place is refused when it is made, naming the joint (a wrong length was an
IndexError after start-up, an out-of-limit or NaN angle became the PD target unchecked)."""

from __future__ import annotations

import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.poses import InitialPose


def test_the_nominal_pose_and_every_task_start_are_placeable():
    from a1_core.tasks import TASKS

    InitialPose()
    for task in TASKS.values():
        for pose in task.key_poses:
            InitialPose(**{**pose.__dict__})


@pytest.mark.parametrize(
    ("joints", "phrase"),
    [
        (np.zeros(11), "12 finite angles"),
        (np.full(12, np.nan), "12 finite angles"),
        (cv.NOMINAL_POSE + np.eye(12)[2] * 10.0, cv.JOINT_NAMES[2]),
    ],
)
def test_a_start_pose_the_simulator_cannot_place_is_refused(joints, phrase):
    with pytest.raises(ValueError, match=phrase):
        InitialPose(joints=joints)


def test_a_non_finite_base_pose_is_refused():
    with pytest.raises(ValueError, match="height is nan, not a finite number"):
        InitialPose(height=float("nan"))


def test_a_base_pose_outside_its_range_is_refused_by_name():
    with pytest.raises(ValueError, match=r"roll is 7.0; it must lie in \[-6.28319, 6.28319\]"):
        InitialPose(roll=7.0)
