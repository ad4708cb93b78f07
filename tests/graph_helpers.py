"""Running real node processes in tests: private ROS domain, logs under tmp, stop by PID."""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import torch
from a1_core.checkpoint import PolicyMetadata, save_policy, standing_policy
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]
LOCKSTEP_CONFIG = ROOT / "ros_ws/src/a1_bringup/config/stack_lockstep.yaml"
REALTIME_CONFIG = ROOT / "ros_ws/src/a1_bringup/config/stack_realtime.yaml"


@contextlib.contextmanager
def ros_in_this_process(tmp_path: Path, args: list[str] | None = None) -> Iterator[None]:
    """rclpy in the test process on a private domain, with ROS_HOME and the logs under tmp; restores the
    environment and shuts rclpy down afterwards."""
    import rclpy

    saved = dict(os.environ)
    os.environ.update({k: v for k, v in ros_env(tmp_path).items() if k.startswith("ROS_")})
    rclpy.init(args=args)
    try:
        yield
    finally:
        rclpy.try_shutdown()
        os.environ.clear()
        os.environ.update(saved)


def ros_env(tmp_path: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.randint(1, 100))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_HOME"] = str(tmp_path / "ros_home")
    env["ROS_LOG_DIR"] = str(tmp_path / "ros_log")
    env["RCUTILS_COLORIZED_OUTPUT"] = "0"
    return env


def wobbly_policy(
    folder: Path,
    layout: Layout | None = None,
    seed: int = 0,
    scale: float = 0.02,
    estimator: EstimatorConfig | None = None,
) -> Path:
    """A standing policy whose output also depends (a little) on every input: a known, non-trivial policy."""
    task = get_task("trot")
    layout = layout or Layout.named("full", phase=True)
    estimator = estimator or EstimatorConfig()
    actor = standing_policy(task.name, layout, task.action_bounds, estimator)
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        last = actor.net[-1]
        last.weight[: actor.action_dim] = scale * torch.randn(last.weight[: actor.action_dim].shape, generator=gen)
    save_policy(
        folder,
        actor,
        PolicyMetadata(
            task.name, layout, task.action_bounds, estimator, produced_by={"command": "tests", "trained": False}
        ),
    )
    return folder


def node_cmd(module: str, *ros_args: str) -> list[str]:
    return [sys.executable, "-u", "-m", module, "--ros-args", *ros_args]


class Procs:
    """Processes started by a test, each stopped by its own PID at the end."""

    def __init__(self, env: dict[str, str], log_dir: Path) -> None:
        self.env, self.log_dir = env, log_dir
        self.items: list[tuple[str, subprocess.Popen]] = []
        log_dir.mkdir(parents=True, exist_ok=True)

    def start(self, name: str, cmd: list[str]) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "w")  # noqa: SIM115
        proc = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.items.append((name, proc))
        return proc

    def log(self, name: str) -> str:
        return (self.log_dir / f"{name}.log").read_text(errors="replace")

    def stop(self, proc: subprocess.Popen, sig: int = signal.SIGINT, timeout: float = 10.0) -> int:
        if proc.poll() is None:
            proc.send_signal(sig)
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        return proc.returncode

    def stop_all(self) -> None:
        for _, proc in reversed(self.items):
            self.stop(proc)


def wait_for(predicate, timeout: float, period: float = 0.1) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return False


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
