"""The layout of a1_msgs/SensorSamples: a control period's sensor samples as flat arrays (no ROS imports).

The lockstep simulator fills it; the estimator (`a1_core.messages.parts_from_sample_arrays`) and the
offline tools read it back into the same numbers the four sensor topics carry.
"""

from __future__ import annotations

import numpy as np

from a1_core.sensors import RawSensors

SAMPLE_FIELDS = (  # a1_msgs/SensorSamples array, and the values it holds per sample
    ("joint_position", 12),
    ("joint_velocity", 12),
    ("joint_effort", 12),
    ("imu_orientation", 4),
    ("imu_angular_velocity", 3),
    ("imu_linear_acceleration", 3),
    ("foot_force", 12),
    ("odom_position", 3),
    ("odom_orientation", 4),
    ("odom_linear_velocity", 3),
)


def sample_arrays(samples: list[tuple[int, RawSensors, np.ndarray]]) -> dict[str, np.ndarray]:
    """a1_msgs/SensorSamples arrays of (stamp ns, sensors, odometry twist in the base frame) samples: the
    numbers the four sensor messages of each sample carry (canonical joint order, flattened rows)."""
    rows: dict[str, list[np.ndarray]] = {name: [] for name, _ in SAMPLE_FIELDS}
    for _, raw, odom_velocity_base in samples:
        for name, values in (
            ("joint_position", raw.joint_position),
            ("joint_velocity", raw.joint_velocity),
            ("joint_effort", raw.joint_torque),
            ("imu_orientation", raw.imu_orientation),
            ("imu_angular_velocity", raw.imu_angular_velocity),
            ("imu_linear_acceleration", raw.imu_linear_acceleration),
            ("foot_force", raw.foot_forces),
            ("odom_position", raw.base_position),
            ("odom_orientation", raw.imu_orientation),
            ("odom_linear_velocity", odom_velocity_base),
        ):
            rows[name].append(np.asarray(values, dtype=np.float64).ravel())
    out = {name: np.concatenate(rows[name]) if samples else np.zeros(0) for name, _ in SAMPLE_FIELDS}
    out["stamp_ns"] = np.array([ns for ns, _, _ in samples], dtype=np.int64)
    return out
