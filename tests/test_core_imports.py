"""The no-ROS cores import with neither rclpy nor PyBullet (nor the generated messages) present: an estimator on a
real robot, the training code and the offline analysis need none of them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# every module of the core package and of the offline analysis, found by walking the packages (a new module is
# checked without being listed), plus the bag reader and the learners
CORE_PACKAGES = ("a1_core", "a1_saliency")
CORES = (
    "a1_bag.bagfile",
    "a1_core.typestore",
    "a1_sim.config",
    "a1_sim.terrain",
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
import pkgutil
modules = list({cores!r})
for package in {packages!r}:
    root = importlib.import_module(package)
    modules += [package + "." + m.name for m in pkgutil.iter_modules(root.__path__)]
failed = []
for module in modules:
    try:
        importlib.import_module(module)
    except ImportError as err:
        failed.append(module + ": " + str(err))
print("\\n".join(failed))
"""


def test_the_cores_import_without_ros_or_pybullet():
    code = PROBE.format(blocked=BLOCKED, cores=CORES, packages=CORE_PACKAGES)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "", result.stdout


def test_the_parameter_tables_a1_stack_checks_import_without_ros_or_torch():
    """a1-stack refuses a bad parameter file before any node starts, so the tables it checks against load fast."""
    tables = ("a1_policy.node_parameters", "a1_bag_transport.recorder_params")
    code = PROBE.format(blocked=(*BLOCKED, "torch"), cores=tables, packages=())
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "", result.stdout


def test_a1_stack_reads_the_policys_settings_without_torch():
    """The launcher checks a parameter file against the policy's settings before any node starts: reading
    policy.json must not import the learner's framework (it took 2 s per refusal when it did)."""
    check = (
        "from pathlib import Path\n"
        "from a1_bringup.stack import configure_estimator_from_policy\n"
        "params = {}\n"
        f"configure_estimator_from_policy(params, Path({str(ROOT / 'policies/scratch/trot_full_sigma05')!r}), "
        "Path('stack.yaml'))\n"
        "assert params['gait_period'] > 0, params\n"
    )
    code = PROBE.format(blocked=(*BLOCKED, "torch"), cores=(), packages=()) + check
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
