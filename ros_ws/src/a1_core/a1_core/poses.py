"""Where a reset puts the robot: a plain value (no PyBullet), so tasks and training describe starts without one."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from a1_core import convention as cv
from a1_core.settings import check_ranges, setting

TURN = 2 * math.pi  # an angle of the start pose lies within one turn either way


@dataclass
class InitialPose:
    """Where a reset puts the robot: base height (m), roll/pitch/yaw (rad), canonical joints (rad)."""

    height: float = setting(cv.NOMINAL_HEIGHT, "start height of the base (m)", 0.0, 2.0)
    roll: float = setting(0.0, "start roll (rad)", -TURN, TURN)
    pitch: float = setting(0.0, "start pitch (rad)", -TURN, TURN)
    yaw: float = setting(0.0, "start yaw (rad)", -TURN, TURN)
    joints: np.ndarray = setting(
        description="start joint angles (rad, canonical order)", default_factory=lambda: cv.NOMINAL_POSE.copy()
    )
    x: float = setting(0.0, "start x of the base (m)", -1e4, 1e4)
    y: float = setting(0.0, "start y of the base (m)", -1e4, 1e4)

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
        check_ranges(self, "initial pose")
        self.joints = joints
