"""The workspace builds as a normal ROS 2 workspace: colcon, executables where `ros2 run` looks."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from graph_helpers import ROOT

pytestmark = pytest.mark.slow

EXECUTABLES = {
    "a1_core": [],
    "a1_ros": [],
    "a1_sim": ["sim_node"],
    "a1_policy": ["estimator_node", "policy_node", "control_node", "saliency_node"],
    "a1_bag": [],
    "a1_bag_transport": ["recorder_node", "player_node", "a1-record", "a1-play"],
    "a1_saliency": ["a1-saliency"],
    "a1_bringup": ["a1-stack"],
}


def test_colcon_build_installs_a_ros2_workspace(tmp_path):
    env = dict(os.environ)
    env["AMENT_PREFIX_PATH"] = sys.prefix
    cmd = [
        "colcon",
        "--log-base",
        str(tmp_path / "log"),
        "build",
        "--build-base",
        str(tmp_path / "build"),
        "--install-base",
        str(tmp_path / "install"),
        "--event-handlers",
        "console_direct-",
        "--cmake-args",
        "-DBUILD_TESTING=OFF",
        f"-DPython3_EXECUTABLE={sys.executable}",
    ]
    result = subprocess.run(cmd, cwd=ROOT / "ros_ws", env=env, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    install = tmp_path / "install"
    for package, executables in EXECUTABLES.items():
        marker = install / package / "share/ament_index/resource_index/packages" / package
        assert marker.exists(), marker
        for exe in executables:
            path = install / package / "lib" / package / exe
            assert path.exists() and os.access(path, os.X_OK), path
    assert (install / "a1_bringup/share/a1_bringup/launch/a1_stack.launch.py").exists()
    assert (install / "a1_bringup/share/a1_bringup/config/stack_lockstep.yaml").exists()
    assert list(Path(install / "a1_msgs/share/a1_msgs/msg").glob("*.msg"))
    generated = install / "a1_msgs/lib/python3.11/site-packages/a1_msgs/msg/_policy_step.py"
    assert generated.exists()
    # and `colcon test` runs in the built workspace: each package's own unit tests (the slow ones, which start
    # nodes, run in `make test` beside the suite in tests/; a leading space keeps colcon from reading -m itself)
    tested = subprocess.run(
        [*cmd[:3], "test", *cmd[4:8], "--event-handlers", "console_direct-", "--pytest-args", " -m", "not slow"],
        cwd=ROOT / "ros_ws",
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert tested.returncode == 0, tested.stdout[-3000:] + tested.stderr[-3000:]
    assert "packages finished" in tested.stdout + tested.stderr
    for package in sorted(p.parent.name for p in (ROOT / "ros_ws/src").glob("*/test")):  # ran, and passed
        report = ET.parse(tmp_path / "build" / package / "pytest.xml").getroot()
        suite = report if report.tag == "testsuite" else report.find("testsuite")
        assert suite is not None and int(suite.get("tests", 0)) > 0, package
        assert int(suite.get("failures", 0)) + int(suite.get("errors", 0)) == 0, package
