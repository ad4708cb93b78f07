"""Leg forward kinematics of the A1 in the canonical joint convention.

Geometry from the pybullet_data A1 URDF: hip joints at (+-0.183, +-0.047, 0) from the trunk,
thigh joint 0.08505 m outboard of the hip, thigh and calf 0.2 m each. Feet are the toe-link
centres (a 0.02 m sphere). The tests check this against PyBullet's own link states.
"""

from __future__ import annotations

import numpy as np

from a1_core.convention import LEG_NAMES

HIP_OFFSETS = np.array(
    [[0.183 if leg[0] == "F" else -0.183, 0.047 if leg[1] == "L" else -0.047, 0.0] for leg in LEG_NAMES]
)
THIGH_OFFSET_Y = np.array([0.08505 if leg[1] == "L" else -0.08505 for leg in LEG_NAMES])
THIGH_LENGTH = 0.2
CALF_LENGTH = 0.2
FOOT_RADIUS = 0.02


def leg_points_base(q: np.ndarray) -> np.ndarray:
    """Each leg's hip joint, thigh joint, knee and foot in the base frame, shape [..., 4, 4, 3] (leg, point,
    xyz), from canonical joint angles [..., 12]: the URDF's hip, upper, lower and toe link origins."""
    q = np.asarray(q, dtype=np.float64).reshape(*np.shape(q)[:-1], 4, 3)
    # the URDF axes are the negation of the canonical ones
    roll, pitch, knee = -q[..., 0], -q[..., 1], -q[..., 2]
    zero = np.zeros_like(pitch)
    y = np.broadcast_to(THIGH_OFFSET_Y, pitch.shape)
    knee_x, knee_z = -THIGH_LENGTH * np.sin(pitch), -THIGH_LENGTH * np.cos(pitch)
    foot_x = knee_x - CALF_LENGTH * np.sin(pitch + knee)
    foot_z = knee_z - CALF_LENGTH * np.cos(pitch + knee)
    # in the hip frame before its roll: (x, y, z) of hip, thigh joint, knee, foot
    points = np.stack(
        [
            np.stack([zero, zero, zero], axis=-1),
            np.stack([zero, y, zero], axis=-1),
            np.stack([knee_x, y, knee_z], axis=-1),
            np.stack([foot_x, y, foot_z], axis=-1),
        ],
        axis=-2,
    )
    # rotate about the hip x axis by the roll angle
    cr, sr = np.cos(roll)[..., None], np.sin(roll)[..., None]
    px, py, pz = points[..., 0], points[..., 1], points[..., 2]
    rolled = np.stack([px, cr * py - sr * pz, sr * py + cr * pz], axis=-1)
    return rolled + HIP_OFFSETS[:, None, :]


def foot_positions_base(q: np.ndarray) -> np.ndarray:
    """Foot positions in the base frame, shape [..., 4, 3], from canonical joint angles [..., 12]."""
    return leg_points_base(q)[..., 3, :]


def foot_jacobians(q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Per-leg 3x3 Jacobians d(foot position)/d(leg joints), shape [4, 3, 3], central differences."""
    q = np.asarray(q, dtype=np.float64)
    jac = np.empty((4, 3, 3))
    for k in range(3):  # perturb joint kind k of every leg at once: legs are independent
        dq = np.zeros(12)
        dq[k::3] = step
        diff = (foot_positions_base(q + dq) - foot_positions_base(q - dq)) / (2 * step)
        jac[:, :, k] = diff
    return jac


def foot_velocities_base(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Foot velocities relative to the base, in the base frame, shape [4, 3]."""
    jac = foot_jacobians(q)
    return np.einsum("lij,lj->li", jac, np.asarray(dq, dtype=np.float64).reshape(4, 3))
