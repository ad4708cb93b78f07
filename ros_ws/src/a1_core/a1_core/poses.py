"""Where a reset puts the robot: a plain value (no PyBullet), so tasks and training describe starts without one."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from a1_core import convention as cv


@dataclass
class InitialPose:
    """Where a reset puts the robot: base height (m), roll/pitch/yaw (rad), canonical joints (rad)."""

    height: float = cv.NOMINAL_HEIGHT
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    joints: np.ndarray = field(default_factory=lambda: cv.NOMINAL_POSE.copy())
    x: float = 0.0
    y: float = 0.0
