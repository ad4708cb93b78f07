"""What a node parameter is: its default, what it means, whether it may change while the node runs, and its
range. No ROS imports, so launchers and docs read the same table the nodes declare (ros_io.declare_and_read
turns each into a ROS parameter with a descriptor: `ros2 param set` on a read-only one is refused)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Param:
    default: Any
    description: str
    read_only: bool = True  # read once at start: changing it later would not take effect, so it is refused
    low: float | None = None  # inclusive range for numbers (both or neither)
    high: float | None = None


def as_param(name: str, value: Any, owner: str = "read at start") -> Param:
    """A plain default as a read-only Param (for settings tables such as SimConfig's fields)."""
    return value if isinstance(value, Param) else Param(value, f"{name} ({owner})")
