"""Plain data records of what the simulator (or a real driver) reports. SI units, canonical joints."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class RawSensors:
    """What a robot's own sensors give at one instant (the estimator's only inputs).

    joint_*: canonical order. imu_orientation: base-to-world quaternion (x, y, z, w);
    imu_angular_velocity and imu_linear_acceleration: base frame (REP 103, specific force, so
    +9.81 on z when at rest). foot_forces: the whole contact force on each foot from what
    it stands on (ground, rubble, a box; not the robot itself), world frame, [4, 3].
    base_position / base_linear_velocity: an external odometry source in the world frame (in
    simulation the ground truth, plus noise when the noise scenario is on).
    """

    stamp: float
    joint_position: np.ndarray
    joint_velocity: np.ndarray
    joint_torque: np.ndarray
    imu_orientation: np.ndarray
    imu_angular_velocity: np.ndarray
    imu_linear_acceleration: np.ndarray
    foot_forces: np.ndarray
    base_position: np.ndarray
    base_linear_velocity: np.ndarray


# The largest magnitude any reading of each sensor field can have on a robot of the A1's class, in SI units, keyed
# as a1_core.messages.SensorParts names the fields: about ten times the range of the feedback state each feeds
# (a1_core.states' plausible ranges), so they refuse corruption (a driver's garbage, 1e200) and never a hard
# landing; a refused sample never reaches the filters.
RAW_MAGNITUDE_LIMITS = {
    "joint_position": 63.0,  # rad (ten turns)
    "joint_velocity": 2000.0,  # rad/s
    "joint_effort": 2000.0,  # N m
    "imu_angular_velocity": 600.0,  # rad/s
    "imu_linear_acceleration": 1e4,  # m/s^2 (about 1000 g)
    "foot_forces": 1e5,  # N
    "odom_position": 1e5,  # m
    "odom_velocity_base": 200.0,  # m/s
}
QUATERNION_NORM_TOLERANCE = 0.01  # |norm - 1| of an orientation; a driver without attitude sends zeros


@dataclass
class GroundTruth:
    """Simulation-only truth for evaluation: world-frame base state, feet and ground contacts."""

    stamp: float
    base_position: np.ndarray
    base_orientation: np.ndarray
    base_linear_velocity: np.ndarray
    base_angular_velocity: np.ndarray
    foot_positions: np.ndarray  # [4, 3] world frame, toe centres, canonical leg order
    foot_velocities: np.ndarray  # [4, 3] world frame
    foot_contacts: np.ndarray  # [4] bool, foot touches the ground
    body_ground_contact: bool  # any link other than a foot touches the ground
    contact_links: list[str] = field(default_factory=list)  # names of robot links touching ground
