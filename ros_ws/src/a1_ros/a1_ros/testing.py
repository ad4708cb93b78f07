"""Test helpers for code that starts ROS nodes: a private domain per test (random ROS_DOMAIN_ID, discovery on
this host only, ROS_HOME and the logs under the test's folder) and processes stopped by their own PIDs. Used by
the packages' own tests and the suite in tests/ (as a1_sim.testing is for simulators)."""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any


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


def rclpy_context(env: dict[str, str]) -> Any:
    """A started rclpy context of the test's own, on the domain of `env` (from `ros_env`) and with its discovery
    range, so the test process talks to the nodes it started and no other graph; the process's environment is
    restored after init. Shut it down with rclpy.try_shutdown(context=...)."""
    import rclpy

    saved = dict(os.environ)
    os.environ.update({k: v for k, v in env.items() if k.startswith("ROS_")})
    try:
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=int(env["ROS_DOMAIN_ID"]))
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return context


def ros_env(tmp_path: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.randint(1, 100))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_HOME"] = str(tmp_path / "ros_home")
    env["ROS_LOG_DIR"] = str(tmp_path / "ros_log")
    env["RCUTILS_COLORIZED_OUTPUT"] = "0"
    return env


def node_cmd(module: str, *ros_args: str) -> list[str]:
    return [sys.executable, "-u", "-m", module, "--ros-args", *ros_args]


def recorder_cmd(bag: Path, topics: list[str] | None = None, *params: str, node_name: str = "") -> list[str]:
    """The recorder node writing BAG, of `topics` (default: the whole stack), with further `name:=value` params
    (and under another node name than the stack's recorder, given `node_name`)."""
    args = ["-r", f"__node:={node_name}"] if node_name else []
    args += ["-p", f"output:={bag}"]
    if topics:
        args += ["-p", f"topics:=[{','.join(topics)}]"]
    for param in params:
        args += ["-p", param]
    return node_cmd("a1_bag_transport.recorder_node", *args)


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


def wait_for(predicate: Callable[[], object], timeout: float, period: float = 0.1) -> bool:
    """Polls `predicate` until it holds (True) or `timeout` seconds pass (False): tests wait on events, not sleeps."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return False
