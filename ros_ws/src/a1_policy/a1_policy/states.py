"""The nine feedback states: names, sizes and how each is computed from raw sensors.

One definition serves the training environment, the estimator node and the offline tools.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from a1_sim import convention as cv
from a1_sim.contact import CONTACT_MODES, ContactModel  # noqa: F401 - re-exported
from a1_sim.kinematics import foot_positions_base
from a1_sim.rotations import quat_to_matrices
from a1_sim.sensors import RawSensors

# canonical order: names and sizes (64 in all); the phase vector is separate and never filtered
STATE_DIMS: dict[str, int] = {
    "joint_position": 12,
    "gravity_vector": 3,
    "base_linear_velocity": 3,
    "base_angular_velocity": 3,
    "foot_position": 12,
    "base_position": 3,
    "foot_contact": 4,
    "joint_torque": 12,
    "joint_velocity": 12,
}
STATE_NAMES: tuple[str, ...] = tuple(STATE_DIMS)
PHASE = "phase"
PHASE_DIM = 2

# What a working robot can report for each state (SI units, every dimension): a deployed policy treats
# a value outside its state's range like a non-finite one (safe hold), since the float32 network
# overflows on garbage such as 1e30 long before any real reading gets there. Wide on purpose: a fall
# or a hard impact is in range; a corrupt message or a broken driver is not.
PLAUSIBLE_RANGE: dict[str, tuple[float, float]] = {
    "joint_position": (-2.0 * np.pi, 2.0 * np.pi),  # rad
    "gravity_vector": (-1.5, 1.5),  # unit vector in the base frame
    "base_linear_velocity": (-20.0, 20.0),  # m/s
    "base_angular_velocity": (-60.0, 60.0),  # rad/s
    "foot_position": (-2.0, 2.0),  # m, base frame
    "base_position": (-1.0e4, 1.0e4),  # m, odometry frame
    "foot_contact": (-0.5, 50.0),  # sigmoid in [0, 1], or force / body weight
    "joint_torque": (-200.0, 200.0),  # N m (the motors saturate at 33.5)
    "joint_velocity": (-200.0, 200.0),  # rad/s
    PHASE: (-1.0 - 1e-6, 1.0 + 1e-6),  # sin and cos
}


def implausible(name: str, values: np.ndarray) -> str | None:
    """Why `values` cannot be a reading of state `name` (wrong size, non-finite, out of range), or None."""
    expected = PHASE_DIM if name == PHASE else STATE_DIMS[name]
    if values.shape != (expected,):
        return f"{values.size} values where {name} has {expected}"
    if not np.all(np.isfinite(values)):
        return f"non-finite values {values.tolist()}"
    low, high = PLAUSIBLE_RANGE[name]
    if np.any(values < low) or np.any(values > high):
        worst = float(values[np.argmax(np.maximum(low - values, values - high))])
        return f"value {worst:g} outside the plausible range [{low:g}, {high:g}]"
    return None


_AXES = ("x", "y", "z")
_DIM_LABELS: dict[str, tuple[str, ...]] = {
    "joint_position": cv.JOINT_NAMES,
    "gravity_vector": _AXES,
    "base_linear_velocity": _AXES,
    "base_angular_velocity": _AXES,
    "foot_position": tuple(f"{leg}_{a}" for leg in cv.LEG_NAMES for a in _AXES),
    "base_position": _AXES,
    "foot_contact": cv.LEG_NAMES,
    "joint_torque": cv.JOINT_NAMES,
    "joint_velocity": cv.JOINT_NAMES,
    PHASE: ("sin", "cos"),
}


def dimension_labels(name: str) -> tuple[str, ...]:
    """Per-dimension labels of a state (joint names, axes or legs), for plots and reports."""
    return _DIM_LABELS[name]


STATE_SLICES: dict[str, slice] = {}
_offset = 0
for _name, _dim in STATE_DIMS.items():
    STATE_SLICES[_name] = slice(_offset, _offset + _dim)
    _offset += _dim
STATE_SIZE = _offset  # 64: all nine states side by side, in STATE_NAMES order


def compute_state_matrix(
    samples: Sequence[RawSensors], base_linear_velocity_world: np.ndarray, contact: ContactModel
) -> np.ndarray:
    """The nine unfiltered feedback states of each raw sample, one row [STATE_SIZE] per sample.

    Vectorised over the samples of a control period (20 at 500 Hz), so filtering at the sensor rate
    costs little more than filtering once per step. `base_linear_velocity_world` [n, 3] is passed in so
    the caller chooses its source (odometry or the IMU/leg-kinematics estimate).
    """
    n = len(samples)
    orientation = np.array([r.imu_orientation for r in samples], dtype=np.float64)
    joints = np.array([r.joint_position for r in samples], dtype=np.float64)
    rot = quat_to_matrices(orientation)  # base to world
    x, y, z, w = orientation.T
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    c, s = np.cos(yaw), np.sin(yaw)

    def to_heading(v: np.ndarray) -> np.ndarray:  # world vectors [n, ..., 3] into each sample's heading frame
        cc, ss = c.reshape(n, *([1] * (v.ndim - 2))), s.reshape(n, *([1] * (v.ndim - 2)))
        return np.stack([cc * v[..., 0] + ss * v[..., 1], cc * v[..., 1] - ss * v[..., 0], v[..., 2]], axis=-1)

    feet_world = np.einsum("nij,nlj->nli", rot, foot_positions_base(joints))  # foot minus base, world axes
    out = np.empty((n, STATE_SIZE))
    out[:, STATE_SLICES["joint_position"]] = joints
    out[:, STATE_SLICES["gravity_vector"]] = -rot[:, 2, :]  # R^T (0, 0, -1)
    out[:, STATE_SLICES["base_linear_velocity"]] = to_heading(np.asarray(base_linear_velocity_world, np.float64))
    out[:, STATE_SLICES["base_angular_velocity"]] = [r.imu_angular_velocity for r in samples]
    out[:, STATE_SLICES["foot_position"]] = to_heading(feet_world).reshape(n, -1)
    out[:, STATE_SLICES["base_position"]] = [r.base_position for r in samples]
    out[:, STATE_SLICES["foot_contact"]] = contact(np.array([r.foot_forces for r in samples], dtype=np.float64))
    out[:, STATE_SLICES["joint_torque"]] = np.array([r.joint_torque for r in samples]) / cv.MAX_TORQUE
    out[:, STATE_SLICES["joint_velocity"]] = np.array([r.joint_velocity for r in samples]) / cv.MAX_JOINT_VELOCITY
    return out


def split_states(row: np.ndarray) -> dict[str, np.ndarray]:
    """One STATE_SIZE row as the nine named states (views)."""
    return {name: row[cut] for name, cut in STATE_SLICES.items()}


def compute_states(
    raw: RawSensors, base_linear_velocity_world: np.ndarray, contact: ContactModel
) -> dict[str, np.ndarray]:
    """The nine unfiltered feedback states of one raw sample, by name."""
    velocity = np.asarray(base_linear_velocity_world, dtype=np.float64).reshape(1, 3)
    return split_states(compute_state_matrix([raw], velocity, contact)[0])


def phase_vector(step: int, gait_period: float, control_rate_hz: float) -> np.ndarray:
    """Feed-forward phase (sin 2 pi phi, cos 2 pi phi), phi = (k mod T f_c) / (T f_c); no reset."""
    steps_per_cycle = gait_period * control_rate_hz
    phi = (step % steps_per_cycle) / steps_per_cycle
    return np.array([np.sin(2 * np.pi * phi), np.cos(2 * np.pi * phi)])
