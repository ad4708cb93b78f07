"""The no-ROS cores import with neither rclpy nor PyBullet (nor the generated messages) present: an estimator on a
real robot, the training code and the offline analysis need none of them."""

from __future__ import annotations

import subprocess
import sys

CORES = (
    "a1_sim.convention",
    "a1_sim.config",
    "a1_sim.filters",
    "a1_sim.kinematics",
    "a1_sim.rotations",
    "a1_sim.sensors",
    "a1_sim.terrain",
    "a1_policy.actions",
    "a1_policy.checkpoint",
    "a1_policy.controller",
    "a1_policy.estimator",
    "a1_policy.layouts",
    "a1_policy.network",
    "a1_policy.observation",
    "a1_policy.states",
    "a1_policy.tasks",
    "a1_policy.velocity",
    "a1_saliency.analysis",
    "a1_saliency.attribution",
    "a1_saliency.metrics",
    "a1_saliency.relu_ig",
    "a1_saliency.saliency",
    "training.sac",
    "training.crossq",
    "training.rewards",
)
BLOCKED = ("rclpy", "pybullet", "pybullet_data", "a1_msgs", "rosidl_runtime_py", "sensor_msgs", "std_msgs")

PROBE = """
import importlib, importlib.abc, sys
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {blocked!r}:
            raise ImportError("blocked: " + name)
sys.meta_path.insert(0, Blocked())
failed = []
for module in {cores!r}:
    try:
        importlib.import_module(module)
    except ImportError as err:
        failed.append(module + ": " + str(err))
print("\\n".join(failed))
"""


def test_the_cores_import_without_ros_or_pybullet():
    code = PROBE.format(blocked=BLOCKED, cores=CORES)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "", result.stdout
