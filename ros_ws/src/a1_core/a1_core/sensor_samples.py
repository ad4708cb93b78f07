"""The layout of a1_msgs/SensorSamples: sensor samples as flat arrays (no ROS imports).

The simulator fills it (a control period's samples in lockstep, one sample in realtime); the estimator
(`a1_core.messages.parts_from_sample_arrays`) and the offline tools read it back into the same numbers the four
sensor topics carry.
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
    raws = [raw for _, raw, _ in samples]
    columns = {
        "joint_position": [r.joint_position for r in raws],
        "joint_velocity": [r.joint_velocity for r in raws],
        "joint_effort": [r.joint_torque for r in raws],
        "imu_orientation": [r.imu_orientation for r in raws],
        "imu_angular_velocity": [r.imu_angular_velocity for r in raws],
        "imu_linear_acceleration": [r.imu_linear_acceleration for r in raws],
        "foot_force": [r.foot_forces for r in raws],
        "odom_position": [r.base_position for r in raws],
        "odom_orientation": [r.imu_orientation for r in raws],
        "odom_linear_velocity": [velocity for _, _, velocity in samples],
    }
    out = {}  # one array per field, stacked (sample by sample, each row flattened), not concatenated row by row
    for name, width in SAMPLE_FIELDS:
        stacked = np.asarray(columns[name], dtype=np.float64) if samples else np.zeros(0)
        if stacked.size != len(samples) * width:
            raise ValueError(f"{name}: {stacked.size} values for {len(samples)} samples of {width}")
        out[name] = stacked.reshape(-1)
    out["stamp_ns"] = np.array([ns for ns, _, _ in samples], dtype=np.int64)
    return out
