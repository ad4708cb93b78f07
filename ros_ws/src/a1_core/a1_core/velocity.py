"""Base linear velocity from the IMU and leg kinematics, as a real robot has to get it.

A complementary filter: integrate the IMU's acceleration (specific force rotated to the world,
gravity removed) and pull towards the leg-odometry velocity of the feet in stance (a stance foot
does not move, so the base moves opposite to it).
"""

from __future__ import annotations

import numpy as np

from a1_core.kinematics import foot_positions_base, foot_velocities_base
from a1_core.rotations import quat_to_matrix
from a1_core.sensors import RawSensors

GRAVITY = np.array([0.0, 0.0, -9.81])


class LegImuVelocityEstimator:
    """World-frame base velocity from one RawSensors sample per call."""

    def __init__(self, time_constant: float = 0.05, stance_force: float = 10.0) -> None:
        self.time_constant = time_constant
        self.stance_force = stance_force  # N, above which a foot counts as in stance
        self.velocity = np.zeros(3)
        self._stamp: float | None = None

    def reset(self, raw: RawSensors, velocity: np.ndarray | None = None) -> np.ndarray:
        self.velocity = np.zeros(3) if velocity is None else np.asarray(velocity, dtype=np.float64).copy()
        self._stamp = raw.stamp
        legs = self.leg_odometry(raw)
        if velocity is None and legs is not None:
            self.velocity = legs
        return self.velocity.copy()

    def leg_odometry(self, raw: RawSensors) -> np.ndarray | None:
        """Mean base velocity implied by the stance feet, or None with no foot in stance."""
        stance = np.linalg.norm(raw.foot_forces, axis=1) > self.stance_force
        if not np.any(stance):
            return None
        rot = quat_to_matrix(raw.imu_orientation)
        omega_world = rot @ raw.imu_angular_velocity
        feet_world = (rot @ foot_positions_base(raw.joint_position).T).T
        feet_vel_world = (rot @ foot_velocities_base(raw.joint_position, raw.joint_velocity).T).T
        base_vel = -(feet_vel_world + np.cross(omega_world, feet_world))
        return base_vel[stance].mean(axis=0)

    def update(self, raw: RawSensors) -> np.ndarray:
        if self._stamp is None:
            return self.reset(raw)
        dt = max(raw.stamp - self._stamp, 0.0)
        self._stamp = raw.stamp
        accel_world = quat_to_matrix(raw.imu_orientation) @ raw.imu_linear_acceleration + GRAVITY
        predicted = self.velocity + accel_world * dt
        legs = self.leg_odometry(raw)
        if legs is None:
            self.velocity = predicted
        else:
            gain = 1.0 - np.exp(-dt / self.time_constant) if dt > 0 else 0.0
            self.velocity = predicted + gain * (legs - predicted)
        return self.velocity.copy()
