"""Message definitions for reading and writing bags without ROS: Jazzy's types plus a1_msgs."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore


def a1_msgs_dir() -> Path:
    """The a1_msgs .msg files: the installed share folder, else the source tree beside this package."""
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory("a1_msgs")) / "msg"
        if installed.is_dir():
            return installed
    except (ImportError, LookupError, ValueError):
        pass
    source = Path(__file__).resolve().parents[2] / "a1_msgs" / "msg"
    if source.is_dir():
        return source
    raise FileNotFoundError("a1_msgs message definitions not found: build ros_ws (make setup)")


@lru_cache(maxsize=1)
def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    folder = a1_msgs_dir()
    types = {}
    for path in sorted(folder.glob("*.msg")):  # every a1_msgs type, as the package's CMakeLists lists them
        types.update(get_types_from_msg(path.read_text(), f"a1_msgs/msg/{path.stem}"))
    store.register(types)
    return store


def message_definition(type_name: str) -> str:
    """The ros2msg text (with dependencies) that MCAP schemas and rosbag2 carry."""
    text, _ = typestore().generate_msgdef(type_name, ros_version=2)
    return text
