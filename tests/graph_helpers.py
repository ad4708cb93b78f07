"""Helpers for the suite's whole-graph tests (a1-stack runs, the stack's parameter files); the process and
policy helpers live with the packages (a1_ros.testing, a1_core.testing) and are re-exported here."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from a1_core.testing import wobbly_policy
from a1_ros.testing import Procs, node_cmd, rclpy_context, recorder_cmd, ros_env, ros_in_this_process, wait_for

__all__ = [
    "Procs",
    "node_cmd",
    "rclpy_context",
    "recorder_cmd",
    "ros_env",
    "ros_in_this_process",
    "wait_for",
    "wobbly_policy",
]  # and below

ROOT = Path(__file__).resolve().parents[1]
LOCKSTEP_CONFIG = ROOT / "ros_ws/src/a1_bringup/config/stack_lockstep.yaml"
REALTIME_CONFIG = ROOT / "ros_ws/src/a1_bringup/config/stack_realtime.yaml"


def stack_run(env: dict[str, str], *args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    """`a1-stack run ...`; on a time-out it gets SIGTERM, so it stops its own nodes by PID."""
    cmd = [sys.executable, "-m", "a1_bringup.stack", "run", *args]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.terminate()
        out, err = proc.communicate(timeout=30)
        raise AssertionError(f"a1-stack run timed out after {timeout} s:\n{out}\n{err}") from None
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def policy_steps(bag: Path) -> dict[str, np.ndarray]:
    from a1_bag.bagfile import deserialize, read_messages

    messages, _ = read_messages(bag, {"/a1/policy_step"})
    steps = [deserialize(m) for m in messages]
    return {
        "step": np.array([s.step for s in steps]),
        "observation": np.array([s.observation for s in steps]),
        "action": np.array([s.action for s in steps]),
        "joint_targets": np.array([s.joint_targets for s in steps]),
    }
