"""Foot-contact model: one definition for the simulator node's topic and the estimator's state."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from a1_core import convention as cv

CONTACT_MODES = ("sigmoid", "normalized")


@dataclass(frozen=True)
class ContactModel:
    """Foot contact as a sigmoid of |F| (c1, c2 = 2.0) or |F| / (m g) capped to [0, 1]."""

    mode: str = "sigmoid"
    c1: float = 2.0
    c2: float = 2.0
    robot_weight: float = 12.458 * 9.81  # N, m g of the A1 in the URDF

    def __post_init__(self) -> None:
        if self.mode not in CONTACT_MODES:
            raise ValueError(f"foot contact mode '{self.mode}' must be one of {CONTACT_MODES}")

    def __call__(self, forces: np.ndarray) -> np.ndarray:
        """Contact per foot from foot forces [..., 4, 3]: |F| is the magnitude of the whole 3D contact force
        (normal and friction), as the simulator and a force sensor report it."""
        forces = np.asarray(forces, dtype=np.float64)
        if forces.shape[-2:] != (cv.NUM_LEGS, 3):
            forces = forces.reshape(*forces.shape[:-1], cv.NUM_LEGS, 3)
        magnitude = np.linalg.norm(forces, axis=-1)
        if self.mode == "sigmoid":
            return 1.0 / (1.0 + np.exp(-self.c1 * (magnitude - self.c2)))
        return np.clip(magnitude / self.robot_weight, 0.0, 1.0)
