"""The project's one definition of joint order, names, signs and limits.

Canonical (paper) convention: legs FL, FR, RL, RR; per leg (hip roll, hip pitch, knee).
The pybullet_data A1 URDF orders legs FR, FL, RR, RL and its joint axes are the negation of the
canonical ones, so q_canonical = -q_urdf for every joint. Everything that crosses the URDF
boundary goes through `to_urdf` / `from_urdf`; nothing else knows the URDF order.

sensor_msgs/JointState is read by tools that know only the URDF (robot_state_publisher, RViz, Foxglove),
so /a1/joint_states carries the URDF's joint names and signs (JOINT_STATE_NAMES, values SIGN x canonical),
listed in canonical order; the project's own messages (JointTargets, SensorSamples, PolicyStep) and every
policy keep the canonical names and signs.
"""

from __future__ import annotations

import numpy as np

LEG_NAMES: tuple[str, ...] = ("FL", "FR", "RL", "RR")
JOINT_KINDS: tuple[str, ...] = ("hip_roll", "hip_pitch", "knee")
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{kind}" for leg in LEG_NAMES for kind in JOINT_KINDS)
NUM_JOINTS = 12
NUM_LEGS = 4

URDF_LEG_ORDER: tuple[str, ...] = ("FR", "FL", "RR", "RL")
URDF_JOINT_SUFFIX: tuple[str, ...] = ("hip_joint", "upper_joint", "lower_joint")
URDF_JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{suffix}" for leg in URDF_LEG_ORDER for suffix in URDF_JOINT_SUFFIX)
URDF_FOOT_LINKS: tuple[str, ...] = tuple(f"{leg}_toe" for leg in LEG_NAMES)  # canonical leg order

# canonical index i holds URDF index URDF_INDEX[i]
URDF_INDEX = np.array([URDF_LEG_ORDER.index(leg) * 3 + k for leg in LEG_NAMES for k in range(3)], dtype=np.int64)
# URDF index j holds canonical index CANONICAL_INDEX[j]
CANONICAL_INDEX = np.argsort(URDF_INDEX)
SIGN = -1.0  # q_canonical = SIGN * q_urdf, for all 12 joints
# /a1/joint_states: the URDF name of each canonical joint, in canonical order (values in URDF signs)
JOINT_STATE_NAMES: tuple[str, ...] = tuple(URDF_JOINT_NAMES[j] for j in URDF_INDEX)


def joint_state_mapping(names: tuple[str, ...]) -> tuple[np.ndarray, float] | None:
    """(index of each canonical joint in `names`, factor to canonical signs) for a JointState naming the 12
    joints by their URDF names (factor SIGN) or, as bags recorded before 2026-12-16 do, by their canonical
    names (factor 1); None when `names` is neither set."""
    for known, factor in ((URDF_JOINT_NAMES, SIGN), (JOINT_NAMES, 1.0)):
        if len(names) == NUM_JOINTS and set(names) == set(known):
            canonical = JOINT_STATE_NAMES if known is URDF_JOINT_NAMES else JOINT_NAMES
            return np.array([names.index(n) for n in canonical], dtype=np.int64), factor
    return None


# The robot's left-right mirror (reflection through the base's x-z plane): left and right legs trade places, and a
# hip roll (a rotation about x) changes sign while hip pitch and knee (about y) keep theirs, since every leg's
# joint axes point the same way in the canonical convention.
LEG_MIRROR: tuple[int, ...] = tuple(LEG_NAMES.index(("FR", "FL", "RR", "RL")[i]) for i in range(NUM_LEGS))
JOINT_MIRROR_INDEX = np.array([LEG_MIRROR[leg] * 3 + k for leg in range(NUM_LEGS) for k in range(3)], dtype=np.int64)
JOINT_MIRROR_SIGN: np.ndarray = np.tile([-1.0, 1.0, 1.0], NUM_LEGS)


def mirror_joints(q: np.ndarray) -> np.ndarray:
    """A canonical 12-vector (or [..., 12] array) of joint angles, speeds or torques for the mirrored robot."""
    return JOINT_MIRROR_SIGN * np.asarray(q, dtype=np.float64)[..., JOINT_MIRROR_INDEX]


_DEG = np.pi / 180.0
# per-kind limits in the canonical convention (rad)
_KIND_LOWER = np.array([-46.0, -240.0, 52.5]) * _DEG
_KIND_UPPER = np.array([46.0, 60.0, 154.5]) * _DEG
JOINT_LOWER: np.ndarray = np.tile(_KIND_LOWER, NUM_LEGS)
JOINT_UPPER: np.ndarray = np.tile(_KIND_UPPER, NUM_LEGS)

MAX_TORQUE = 33.5  # N m, the A1 motor limit used for clamping and normalisation
MAX_JOINT_VELOCITY = 12.0  # rad/s, used to normalise joint velocities

NOMINAL_LEG = np.array([0.0, -0.785, 1.57])
NOMINAL_POSE: np.ndarray = np.tile(NOMINAL_LEG, NUM_LEGS)
NOMINAL_HEIGHT = 0.3


def to_urdf(q_canonical: np.ndarray) -> np.ndarray:
    """Canonical 12-vector (or [..., 12] array) to URDF joint order and signs."""
    q = np.asarray(q_canonical, dtype=np.float64)
    return SIGN * q[..., CANONICAL_INDEX]


def from_urdf(q_urdf: np.ndarray) -> np.ndarray:
    """URDF-ordered 12-vector (or [..., 12] array) to the canonical order and signs."""
    q = np.asarray(q_urdf, dtype=np.float64)
    return SIGN * q[..., URDF_INDEX]


def leg_pose(*legs: tuple[float, float, float]) -> np.ndarray:
    """Build a canonical 12-vector from four (hip roll, hip pitch, knee) triples, FL FR RL RR."""
    if len(legs) != NUM_LEGS:
        raise ValueError(f"leg_pose needs 4 legs (FL, FR, RL, RR), got {len(legs)}")
    return np.concatenate([np.asarray(leg, dtype=np.float64) for leg in legs])


def clamp_to_limits(q: np.ndarray) -> np.ndarray:
    """Clamp a canonical joint vector to the joint limits."""
    return np.clip(q, JOINT_LOWER, JOINT_UPPER)
