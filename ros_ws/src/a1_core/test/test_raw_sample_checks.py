"""A sensor sample the estimator cannot use is refused before it reaches the filters: a zero or non-unit
orientation (what a driver without attitude sends) would read as a level robot, and a finite but absurd value
(1e200) would leave the Butterworth state non-finite for good on a robot that never resets."""

from __future__ import annotations

import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.messages import MessageError, SensorParts, raw_sensors_from_parts


def parts(**changes) -> SensorParts:
    values = {
        "stamp_ns": 0,
        "joint_names": cv.JOINT_STATE_NAMES,
        "joint_position": cv.leg_pose(*((0.0, 0.8, -1.6),) * 4),
        "joint_velocity": np.zeros(12),
        "joint_effort": np.zeros(12),
        "imu_orientation": np.array([0.0, 0.0, 0.0, 1.0]),
        "imu_angular_velocity": np.zeros(3),
        "imu_linear_acceleration": np.array([0.0, 0.0, 9.81]),
        "foot_forces": np.zeros((4, 3)),
        "odom_position": np.array([0.0, 0.0, 0.3]),
        "odom_orientation": np.array([0.0, 0.0, 0.0, 1.0]),
        "odom_velocity_base": np.zeros(3),
    }
    return SensorParts(**(values | changes))


def test_a_plausible_sample_passes():
    raw = raw_sensors_from_parts(parts(imu_orientation=np.array([0.0, 0.0, 0.38268343, 0.92387953])))
    assert np.allclose(raw.imu_orientation, [0.0, 0.0, 0.38268343, 0.92387953])


@pytest.mark.parametrize("field", ["imu_orientation", "odom_orientation"])
@pytest.mark.parametrize("q", [[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0], [1e200, 0.0, 0.0, 1.0]])
def test_an_orientation_that_is_not_a_unit_quaternion_is_refused(field, q):
    with pytest.raises(MessageError, match="unit quaternion"):
        raw_sensors_from_parts(parts(**{field: np.array(q)}))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("joint_velocity", 1e308),
        ("joint_position", -1e200),
        ("joint_effort", 1e9),
        ("imu_angular_velocity", 1e9),
        ("imu_linear_acceleration", 1e12),
        ("foot_forces", 1e12),
        ("odom_position", 1e12),
        ("odom_velocity_base", 1e9),
    ],
)
def test_a_finite_but_impossible_value_is_refused_and_named(field, value):
    broken = np.array(getattr(parts(), field), dtype=np.float64)
    broken.flat[0] = value
    with pytest.raises(MessageError, match="beyond what any reading can be"):
        raw_sensors_from_parts(parts(**{field: broken}))
