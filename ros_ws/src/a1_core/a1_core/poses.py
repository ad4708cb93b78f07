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

    def __post_init__(self) -> None:
        """A start the simulator can place: 12 finite joint angles inside the joint limits (the PD loop would
        otherwise drive the joints against their stops from the first tick), and a finite base pose."""
        joints = np.asarray(self.joints, dtype=np.float64)
        if joints.shape != (cv.NUM_JOINTS,) or not np.all(np.isfinite(joints)):
            raise ValueError(f"initial pose joints must be 12 finite angles (rad, canonical order): {self.joints!r}")
        # (1 mrad of slack: the paper's recovery poses round the knee's limit, 0.91630 rad, to 0.916)
        outside = np.flatnonzero(np.abs(cv.clamp_to_limits(joints) - joints) > 1e-3)
        if outside.size:
            i = int(outside[0])
            raise ValueError(
                f"initial pose joint {cv.JOINT_NAMES[i]} at {joints[i]:g} rad is outside its limits; give angles "
                "inside the URDF's range"
            )
        base = (self.height, self.roll, self.pitch, self.yaw, self.x, self.y)
        if not all(isinstance(v, int | float) and np.isfinite(v) for v in base):
            raise ValueError(f"initial pose height, roll, pitch, yaw, x and y must be finite numbers, not {base}")
        self.joints = joints
