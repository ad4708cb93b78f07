"""Every ROS package the code imports is declared in its package's package.xml (so rosdep and colcon see it),
and every Python library it imports is declared as its rosdep key."""

from __future__ import annotations

import ast
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = tuple(
    sorted(p.name for p in (ROOT / "ros_ws/src").iterdir() if (p / "package.xml").is_file() and p.name != "a1_msgs")
)
ROS = {
    "rclpy",
    "builtin_interfaces",
    "geometry_msgs",
    "nav_msgs",
    "rcl_interfaces",
    "rosgraph_msgs",
    "sensor_msgs",
    "std_msgs",
    "std_srvs",
    "tf2_msgs",
    "launch",
    "launch_ros",
    "ament_index_python",
    "a1_msgs",
    *PACKAGES,
}
# Python libraries with a rosdep key; the others (torch, pybullet, safetensors, mcap, rosbags, rich) come from
# requirements.txt through pip, as README says
PYTHON_KEYS = {"numpy": "python3-numpy", "yaml": "python3-yaml", "matplotlib": "python3-matplotlib"}
PYTHON_KEYS["tqdm"] = "python3-tqdm"


def _imports(package: str) -> set[str]:
    found: set[str] = set()
    for path in (ROOT / "ros_ws/src" / package).rglob("*.py"):
        if path.name == "setup.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module.split(".")[0])
    return found


def _declared(package: str) -> set[str]:
    tree = ET.parse(ROOT / "ros_ws/src" / package / "package.xml")
    tags = ("depend", "exec_depend", "build_depend", "test_depend")
    return {e.text.strip() for tag in tags for e in tree.iter(tag) if e.text}


@pytest.mark.parametrize("package", PACKAGES)
def test_every_import_is_declared(package):
    imports, declared = _imports(package), _declared(package)
    ros_missing = {m for m in imports & ROS if m != package} - declared
    python_missing = {PYTHON_KEYS[m] for m in imports if m in PYTHON_KEYS} - declared
    assert not ros_missing, f"{package}/package.xml lacks {sorted(ros_missing)}"
    assert not python_missing, f"{package}/package.xml lacks {sorted(python_missing)}"
