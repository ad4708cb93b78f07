"""Sensor samples for the codec tests, made without a simulator (a1_ros does not depend on one)."""

from __future__ import annotations

import numpy as np
from a1_core.sensors import RawSensors


def random_raw(rng: np.random.Generator) -> RawSensors:
    quat = rng.normal(size=4)
    return RawSensors(
        stamp=float(rng.random()),
        joint_position=rng.normal(size=12),
        joint_velocity=rng.normal(size=12) * 10,
        joint_torque=rng.normal(size=12) * 30,
        imu_orientation=quat / np.linalg.norm(quat),
        imu_angular_velocity=rng.normal(size=3),
        imu_linear_acceleration=rng.normal(size=3) * 9.81,
        foot_forces=rng.normal(size=(4, 3)) * 50,
        base_position=rng.normal(size=3),
        base_linear_velocity=rng.normal(size=3),
    )
