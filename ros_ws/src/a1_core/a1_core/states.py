"""The feedback states: one entry each in `FEEDBACK_STATES` (name, dimension labels, display name, unit, plausible
range, the paper's sensor noise, and how it is computed from raw sensors).

Everything else reads this table: the estimator, the layouts, the policy node's input checks, saliency, figures and
reports. A new state computed from existing sensors is one entry here (motion_imitation's one class per sensor is
the model).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from a1_core import convention as cv
from a1_core.contact import CONTACT_MODES, ContactModel  # noqa: F401 - re-exported
from a1_core.kinematics import foot_positions_base
from a1_core.rotations import quat_to_matrices
from a1_core.sensors import RawSensors

PHASE = "phase"
PHASE_DIM = 2
_AXES = ("x", "y", "z")


class SampleBatch:
    """One control period's raw samples, vectorised: what every state's `compute` reads (the shared pieces,
    such as the base rotation and the heading, are computed once)."""

    def __init__(
        self, samples: Sequence[RawSensors], base_linear_velocity_world: np.ndarray, contact: ContactModel
    ) -> None:
        self.samples = samples
        self.n = len(samples)
        self.base_linear_velocity_world = np.asarray(base_linear_velocity_world, np.float64)
        self.contact = contact

    def field(self, name: str) -> np.ndarray:
        """One RawSensors field of every sample, [n, ...]."""
        return np.array([getattr(r, name) for r in self.samples], dtype=np.float64)

    @cached_property
    def joints(self) -> np.ndarray:
        return self.field("joint_position")

    @cached_property
    def orientation(self) -> np.ndarray:
        """Base to world quaternions (x, y, z, w), [n, 4]."""
        return self.field("imu_orientation")

    @cached_property
    def rotation(self) -> np.ndarray:
        """Base to world, [n, 3, 3]."""
        return quat_to_matrices(self.orientation)

    @cached_property
    def _heading(self) -> tuple[np.ndarray, np.ndarray]:
        x, y, z, w = self.orientation.T
        yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        return np.cos(yaw), np.sin(yaw)

    def to_heading(self, v: np.ndarray) -> np.ndarray:
        """World vectors [n, ..., 3] into each sample's heading frame (yaw removed)."""
        c, s = self._heading
        shape = (self.n, *([1] * (v.ndim - 2)))
        cc, ss = c.reshape(shape), s.reshape(shape)
        return np.stack([cc * v[..., 0] + ss * v[..., 1], cc * v[..., 1] - ss * v[..., 0], v[..., 2]], axis=-1)


@dataclass(frozen=True)
class StateMirror:
    """How a state reads on the left-right mirrored robot: value i of the mirror is `signs[i]` times value
    `index[i]` of the state (a signed permutation of its dimensions)."""

    index: tuple[int, ...]
    signs: tuple[float, ...]


# mirror images of the shapes the states come in: joint vectors, polar vectors (velocity, gravity, positions: y
# flips), axial vectors (angular velocity: x and z flip), one value per leg, and one vector per leg
JOINT_MIRROR = StateMirror(tuple(cv.JOINT_MIRROR_INDEX.tolist()), tuple(cv.JOINT_MIRROR_SIGN.tolist()))
POLAR_MIRROR = StateMirror((0, 1, 2), (1.0, -1.0, 1.0))
AXIAL_MIRROR = StateMirror((0, 1, 2), (-1.0, 1.0, -1.0))
PER_LEG_MIRROR = StateMirror(cv.LEG_MIRROR, (1.0,) * cv.NUM_LEGS)
FEET_MIRROR = StateMirror(
    tuple(cv.LEG_MIRROR[leg] * 3 + a for leg in range(cv.NUM_LEGS) for a in range(3)), (1.0, -1.0, 1.0) * cv.NUM_LEGS
)


@dataclass(frozen=True)
class FeedbackState:
    """One feedback state. `plausible` is what a working robot can report (SI units, every dimension): a deployed
    policy treats a value outside it like a non-finite one (safe hold), since the float32 network overflows on
    garbage such as 1e30 long before any real reading gets there; wide on purpose (a fall or a hard impact is in
    range, a corrupt message or a broken driver is not). `sensor_sigma`: the paper's sensor noise standard
    deviation where it gives one (saliency's sensing accuracy)."""

    name: str
    labels: tuple[str, ...]  # one per dimension: joint names, axes or legs
    display: str
    unit: str
    plausible: tuple[float, float]
    compute: Callable[[SampleBatch], np.ndarray]  # [n, size], unfiltered
    sensor_sigma: float | None = None
    mirror: StateMirror = field(kw_only=True)  # its reading on the mirrored robot (a1_core/mirror.py)

    @property
    def size(self) -> int:
        return len(self.labels)


def _foot_position(b: SampleBatch) -> np.ndarray:
    feet_world = np.einsum("nij,nlj->nli", b.rotation, foot_positions_base(b.joints))  # foot minus base, world axes
    return b.to_heading(feet_world).reshape(b.n, -1)


_FEET_XYZ = tuple(f"{leg}_{a}" for leg in cv.LEG_NAMES for a in _AXES)

# canonical order (the order of every layout and of the estimator's filtered row); the phase is separate, never filtered
FEEDBACK_STATES: tuple[FeedbackState, ...] = (
    FeedbackState(
        "joint_position",
        cv.JOINT_NAMES,
        "joint position",
        "rad",
        (-2.0 * np.pi, 2.0 * np.pi),
        lambda b: b.joints,
        0.02,
        mirror=JOINT_MIRROR,
    ),
    FeedbackState(
        "gravity_vector",
        _AXES,
        "gravity vector",
        "1 (unit vector, base frame)",
        (-1.5, 1.5),
        lambda b: -b.rotation[:, 2, :],
        0.01,  # R^T (0, 0, -1)
        mirror=POLAR_MIRROR,
    ),
    FeedbackState(
        "base_linear_velocity",
        _AXES,
        "base lin. vel.",
        "m/s (heading frame)",
        (-20.0, 20.0),
        lambda b: b.to_heading(b.base_linear_velocity_world),
        0.02,
        mirror=POLAR_MIRROR,
    ),
    FeedbackState(
        "base_angular_velocity",
        _AXES,
        "base ang. vel.",
        "rad/s (base frame)",
        (-60.0, 60.0),
        lambda b: b.field("imu_angular_velocity"),
        0.4,
        mirror=AXIAL_MIRROR,
    ),
    FeedbackState(
        "foot_position",
        _FEET_XYZ,
        "foot position",
        "m (heading frame, from the base)",
        (-2.0, 2.0),
        _foot_position,
        mirror=FEET_MIRROR,
    ),
    FeedbackState(
        "base_position",
        _AXES,
        "base position",
        "m (odometry frame)",
        (-1.0e4, 1.0e4),
        lambda b: b.field("base_position"),
        mirror=POLAR_MIRROR,  # about the odometry frame's x-z plane
    ),
    FeedbackState(
        "foot_contact",
        cv.LEG_NAMES,
        "foot contact",
        "1 (sigmoid of the force, or force / body weight)",
        (-0.5, 50.0),
        lambda b: b.contact(b.field("foot_forces")),
        mirror=PER_LEG_MIRROR,
    ),
    FeedbackState(
        "joint_torque",
        cv.JOINT_NAMES,
        "joint torque",
        f"1 (torque / {cv.MAX_TORQUE} N m)",
        (-200.0, 200.0),
        lambda b: b.field("joint_torque") / cv.MAX_TORQUE,
        mirror=JOINT_MIRROR,
    ),
    FeedbackState(
        "joint_velocity",
        cv.JOINT_NAMES,
        "joint velocity",
        f"1 (joint speed / {cv.MAX_JOINT_VELOCITY} rad/s)",
        (-200.0, 200.0),
        lambda b: b.field("joint_velocity") / cv.MAX_JOINT_VELOCITY,
        mirror=JOINT_MIRROR,
    ),
)
STATES: dict[str, FeedbackState] = {s.name: s for s in FEEDBACK_STATES}
STATE_DIMS: dict[str, int] = {s.name: s.size for s in FEEDBACK_STATES}
STATE_NAMES: tuple[str, ...] = tuple(STATE_DIMS)
PLAUSIBLE_RANGE: dict[str, tuple[float, float]] = {s.name: s.plausible for s in FEEDBACK_STATES}
PLAUSIBLE_RANGE[PHASE] = (-1.0 - 1e-6, 1.0 + 1e-6)  # sin and cos
DISPLAY_NAMES: dict[str, str] = {s.name: s.display for s in FEEDBACK_STATES} | {PHASE: "phase"}
SENSOR_SIGMA: dict[str, float] = {s.name: s.sensor_sigma for s in FEEDBACK_STATES if s.sensor_sigma is not None}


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


def dimension_labels(name: str) -> tuple[str, ...]:
    """Per-dimension labels of a state (joint names, axes or legs), for plots and reports."""
    return ("sin", "cos") if name == PHASE else STATES[name].labels


STATE_SLICES: dict[str, slice] = {}
_offset = 0
for _name, _dim in STATE_DIMS.items():
    STATE_SLICES[_name] = slice(_offset, _offset + _dim)
    _offset += _dim
STATE_SIZE = _offset  # 64 for the nine states, side by side in STATE_NAMES order


def compute_state_matrix(
    samples: Sequence[RawSensors], base_linear_velocity_world: np.ndarray, contact: ContactModel
) -> np.ndarray:
    """The unfiltered feedback states of each raw sample, one row [STATE_SIZE] per sample.

    Vectorised over the samples of a control period (20 at 500 Hz), so filtering at the sensor rate
    costs little more than filtering once per step. `base_linear_velocity_world` [n, 3] is passed in so
    the caller chooses its source (odometry or the IMU/leg-kinematics estimate).
    """
    batch = SampleBatch(samples, base_linear_velocity_world, contact)
    out = np.empty((batch.n, STATE_SIZE))
    for state in FEEDBACK_STATES:
        out[:, STATE_SLICES[state.name]] = state.compute(batch)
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
