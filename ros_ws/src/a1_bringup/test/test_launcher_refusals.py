"""`a1-stack` refuses what it does not understand, before any process starts, and no node outlives it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from a1_bringup.stack import node_key
from a1_core.testing import wobbly_policy
from a1_ros.testing import ros_env, wait_for

PACKAGE = Path(__file__).resolve().parents[1]
LOCKSTEP_CONFIG = PACKAGE / "config/stack_lockstep.yaml"
REALTIME_CONFIG = PACKAGE / "config/stack_realtime.yaml"


def _stack(env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "a1_bringup.stack", "run", *args]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120, cwd=PACKAGE)


def _edited(tmp_path: Path, edit) -> Path:
    config = {node_key(k): v for k, v in yaml.safe_load(LOCKSTEP_CONFIG.read_text()).items()}
    edit(config)
    path = tmp_path / "stack.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def _set(node: str, name: str, value):
    def edit(config):
        config[node]["ros__parameters"][name] = value

    return edit


def _rename_node(config):
    config["a1_polcy"] = config.pop("a1_policy")


def _scenario(config):
    config["a1_sim"]["ros__parameters"]["sim"]["scenario"] = "lava"


def _control_rate(config):
    config["a1_sim"]["ros__parameters"]["sim"]["control_rate_hz"] = 50.0


@pytest.mark.parametrize(
    ("edit", "flags", "expected"),
    [
        (_set("a1_policy", "stale_period", 3.0), [], "unknown parameter a1_policy.stale_period (did you mean"),
        (_rename_node, [], "unknown node 'a1_polcy' (did you mean 'a1_policy'?)"),
        (_set("a1_sim", "duration", -1.0), [], "a1_sim.duration -1.0 must be a number of seconds >= 0"),
        (_set("a1_sim", "duration", 0.0), [], "a1_sim.duration is 0 in lockstep"),
        (_scenario, [], "unknown scenario 'lava'"),
        (_control_rate, [], "a1_sim.sim.control_rate_hz is 50 but"),
        (_set("a1_estimator", "gait_period", 0.3), [], "a1_estimator.gait_period is 0.3 but"),  # the policy's
        (None, ["--duration", "0"], "--duration 0 must be a positive number"),
        (None, ["--duration", "-2"], "--duration -2 must be a positive number"),
    ],
)
def test_a_bad_stack_setting_is_one_error_line_and_exit_2(tmp_path, edit, flags, expected):
    config = _edited(tmp_path, edit) if edit else LOCKSTEP_CONFIG
    policy = wobbly_policy(tmp_path / "policy")
    result = _stack(ros_env(tmp_path), str(config), "--policy", str(policy), *flags)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and expected in lines[0], result.stderr
    assert "processes, logs in" not in result.stdout  # nothing started


def test_an_existing_record_folder_is_refused(tmp_path):
    (tmp_path / "bag").mkdir()
    (tmp_path / "bag" / "keep.txt").write_text("data")
    policy = wobbly_policy(tmp_path / "policy")
    result = _stack(ros_env(tmp_path), str(LOCKSTEP_CONFIG), "--policy", str(policy), "--record", str(tmp_path / "bag"))
    assert result.returncode == 2 and "already exists" in result.stderr
    assert (tmp_path / "bag" / "keep.txt").read_text() == "data"  # nothing lost


def _children_of(params_file: Path) -> list[int]:
    """PIDs of the processes started with this parameter file (the nodes of one a1-stack run)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                cmdline = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if str(params_file).encode() in cmdline:
                pids.append(int(entry.name))
    return pids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
def test_no_node_outlives_a_killed_launcher(tmp_path):
    policy = wobbly_policy(tmp_path / "policy")
    log_dir = tmp_path / "logs"
    cmd = [sys.executable, "-m", "a1_bringup.stack", "run", str(REALTIME_CONFIG), "--policy", str(policy)]
    cmd += ["--duration", "600", "--log-dir", str(log_dir)]
    launcher = subprocess.Popen(cmd, env=ros_env(tmp_path), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    params_file = log_dir / "params.yaml"
    try:
        assert wait_for(lambda: len(_children_of(params_file)) == 3, 60)
        children = _children_of(params_file)
        assert wait_for(lambda: "policy running" in (log_dir / "a1_policy.log").read_text(), 60)
        launcher.send_signal(signal.SIGKILL)
        launcher.wait()
        assert wait_for(lambda: not any(_alive(pid) for pid in children), 30), [p for p in children if _alive(p)]
    finally:
        for pid in _children_of(params_file):
            os.kill(pid, signal.SIGKILL)
        time.sleep(0.1)
