"""The robot's frames as a TF tree (REP 105): odom -> base_link -> every link of the A1 URDF.

`base_link` is the URDF's root link `trunk` (a static identity joins them, so tools that expect either
name find it); each URDF joint becomes the transform from its parent link's frame to its child's. Fixed
joints go to /tf_static once, the twelve revolute ones to /tf at every control instant. No ROS imports:
the sim node packs these as tf2_msgs/TFMessage (a1_ros.wire.TransformsEncoder).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from a1_core.rotations import quat_conjugate, quat_multiply, quat_to_matrix

ODOM_FRAME = "odom"
BASE_FRAME = "base_link"
ROOT_LINK = "trunk"


@dataclass(frozen=True)
class FrameTransform:
    """The pose of frame `child` in frame `parent`: translation (m) and rotation (quaternion x, y, z, w)."""

    parent: str
    child: str
    translation: np.ndarray
    rotation: np.ndarray


def relative(parent: tuple[np.ndarray, np.ndarray], child: tuple[np.ndarray, np.ndarray]) -> tuple:
    """The pose of `child` in `parent`'s frame, both given as world poses."""
    (p_pos, p_rot), (c_pos, c_rot) = parent, child
    translation = quat_to_matrix(p_rot).T @ (np.asarray(c_pos) - np.asarray(p_pos))
    return translation, quat_multiply(quat_conjugate(np.asarray(p_rot)), np.asarray(c_rot))


class RobotFrames:
    """Computes the TF tree from a simulator's link frames (A1Simulator.joint_tree / link_frames)."""

    def __init__(self, joints: list[tuple[str, str, str, bool]]) -> None:
        self.fixed = [(parent, child) for _, parent, child, fixed in joints if fixed]
        self.moving = [(parent, child) for _, parent, child, fixed in joints if not fixed]

    def static(self, frames: dict[str, tuple[np.ndarray, np.ndarray]]) -> list[FrameTransform]:
        """base_link -> trunk (identity) and every fixed joint: what /tf_static carries."""
        identity = FrameTransform(BASE_FRAME, ROOT_LINK, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
        return [identity, *self._transforms(self.fixed, frames)]

    @property
    def static_pairs(self) -> list[tuple[str, str]]:
        """(parent, child) of each transform `static` returns, in its order."""
        return [(BASE_FRAME, ROOT_LINK), *self.fixed]

    @property
    def dynamic_pairs(self) -> list[tuple[str, str]]:
        """(parent, child) of each transform `dynamic` returns, in its order."""
        return [(ODOM_FRAME, BASE_FRAME), *self.moving]

    def dynamic(
        self, frames: dict[str, tuple[np.ndarray, np.ndarray]], odom_position: np.ndarray, odom_orientation: np.ndarray
    ) -> list[FrameTransform]:
        """odom -> base_link (the robot's odometry) and every revolute joint: what /tf carries each step."""
        base = FrameTransform(ODOM_FRAME, BASE_FRAME, np.asarray(odom_position), np.asarray(odom_orientation))
        return [base, *self._transforms(self.moving, frames)]

    @staticmethod
    def _transforms(pairs: list[tuple[str, str]], frames: dict) -> list[FrameTransform]:
        return [FrameTransform(parent, child, *relative(frames[parent], frames[child])) for parent, child in pairs]


def robot_description(urdf: Path) -> str:
    """The URDF as /robot_description carries it: the text PyBullet loads, with each relative mesh path made an
    absolute file:// URI. RViz and Foxglove resolve a mesh against no folder of their own, so `meshes/calf.obj`
    (what the file says) shows no robot; the rewrite changes only those attributes, so every number is the file's."""

    def absolute(match: re.Match[str]) -> str:
        name = match.group(2)
        if "://" in name or name.startswith("/"):
            return match.group(0)
        return f"{match.group(1)}{(urdf.parent / name).resolve().as_uri()}{match.group(3)}"

    return _MESH_FILENAME.sub(absolute, urdf.read_text())


_MESH_FILENAME = re.compile(r'(<mesh\b[^>]*?\bfilename=")([^"]+)(")')
