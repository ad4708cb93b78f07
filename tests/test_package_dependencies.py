"""Every import between the workspace's packages is declared in the importing package's package.xml, and the
layers hold: the cores and the offline analysis import no ROS package of the project (nor rclpy)."""

from __future__ import annotations

import ast
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "ros_ws/src"
PACKAGES = sorted(p.parent.name for p in SRC.glob("*/package.xml"))
NO_ROS = {"a1_core", "a1_bag", "a1_saliency"}  # importable without ROS: training and the offline tools use them


def declared(package: str) -> set[str]:
    root = ET.parse(SRC / package / "package.xml").getroot()
    tags = ("depend", "exec_depend", "build_depend", "build_export_depend")
    return {e.text.strip() for tag in tags for e in root.iter(tag) if e.text}


def imported(package: str) -> dict[str, set[str]]:
    """Top-level package -> the modules of `package` that import it (imports inside functions included)."""
    found: dict[str, set[str]] = {}
    for path in (SRC / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names = [node.module]
            for name in names:
                found.setdefault(name.split(".")[0], set()).add(path.name)
    return found


@pytest.mark.parametrize("package", [p for p in PACKAGES if p != "a1_msgs"])
def test_imports_of_workspace_packages_are_declared(package):
    uses = imported(package)
    undeclared = {
        other: sorted(files)
        for other, files in uses.items()
        if (other in PACKAGES or other == "rclpy") and other != package and other not in declared(package)
    }
    assert not undeclared, f"{package} imports without declaring in package.xml: {undeclared}"


@pytest.mark.parametrize("package", sorted(NO_ROS))
def test_the_no_ros_packages_import_no_ros_layer(package):
    uses = imported(package)
    assert not {"rclpy", "a1_ros", "a1_sim", "a1_policy", "a1_msgs"} & set(uses), uses
    assert not {"rclpy", "a1_ros", "a1_sim", "a1_policy"} & declared(package)


def test_the_deployment_nodes_need_no_simulator_and_no_bag_tools():
    """a1_policy runs on a real robot beside its drivers: it must not pull in PyBullet (a1_sim) or the bag tools;
    the launcher that starts the simulated graph with them lives in a1_bringup."""
    uses, needs = imported("a1_policy"), declared("a1_policy")
    assert not {"a1_sim", "a1_bag", "pybullet"} & set(uses), uses
    assert not {"a1_sim", "a1_bag"} & needs
