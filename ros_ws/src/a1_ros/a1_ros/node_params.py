"""What a node parameter is: its default, what it means, whether it may change while the node runs, and its
range. No ROS imports, so launchers and docs read the same table the nodes declare (ros_io.declare_and_read
turns each into a ROS parameter with a descriptor: `ros2 param set` on a read-only one is refused)."""

from __future__ import annotations

from dataclasses import dataclass, fields, is_dataclass
from typing import Any

from a1_core.settings import described
from a1_core.topics import NODE_NAMES


@dataclass(frozen=True)
class Param:
    default: Any
    description: str
    read_only: bool = True  # read once at start: changing it later would not take effect, so it is refused
    low: float | None = None  # inclusive range for numbers (both or neither)
    high: float | None = None


# which peers a node's first output waits for, by name: a count of subscribers let any `ros2 topic echo` stand in
PEER_PARAMETERS = {
    "recorder_node": Param(
        NODE_NAMES["recorder"],
        "the recorder that wait_for_recorder waits for, by node name (relative: in this node's namespace; "
        "`ros2 bag record`'s is rosbag2_recorder, so give that to every node that waits for it)",
    ),
    "saliency_node": Param(
        NODE_NAMES["saliency"],
        "the live saliency node that wait_for_saliency waits for, by node name (relative: in this node's namespace)",
    ),
}


def as_param(name: str, value: Any, owner: str = "read at start") -> Param:
    """A plain default as a read-only Param (for settings tables such as SimConfig's fields)."""
    return value if isinstance(value, Param) else Param(value, f"{name} ({owner})")


def dataclass_params(obj: Any, owner: str, prefix: str = "") -> dict[str, Param]:
    """A settings dataclass (nested ones flattened to dotted names) as read-only Params, each with the description
    and range its field declares (a1_core.settings.setting); `owner` says who owns the values."""
    out: dict[str, Param] = {}
    for f in fields(obj):
        if not f.init:  # derived from the others
            continue
        value = getattr(obj, f.name)
        name = f"{prefix}{f.name}"
        if is_dataclass(value):
            out.update(dataclass_params(value, owner, name + "."))
        else:
            description, low, high, above = described(f)
            note = f"; above {low:g}" if above and low is not None else ""
            text = f"{description or name}{note} ({owner})"
            plain = value.tolist() if hasattr(value, "tolist") else list(value) if isinstance(value, tuple) else value
            out[name] = Param(plain, text, True, low, high)  # (ROS parameters hold lists, not arrays or tuples)
    return out
