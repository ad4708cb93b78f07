"""Relative names: two graphs under their own namespaces run side by side on one ROS domain, and each bag is
analysed as recorded (its topics under /<namespace>/a1/...)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from a1_bag.bagfile import bag_topics

from tests.graph_helpers import LOCKSTEP_CONFIG, ROOT, ros_env, wobbly_policy

pytestmark = pytest.mark.slow


def test_two_namespaced_graphs_share_a_domain_and_their_bags_are_analysed(tmp_path):
    policy = wobbly_policy(tmp_path / "policy", scale=0.2)
    env = ros_env(tmp_path)  # one domain for both robots
    procs = {}
    for robot in ("robot1", "robot2"):
        cmd = [sys.executable, "-m", "a1_bringup.stack", "run", str(LOCKSTEP_CONFIG), "--policy", str(policy)]
        cmd += ["--duration", "2", "--namespace", robot, "--record", str(tmp_path / robot)]
        cmd += ["--log-dir", str(tmp_path / f"logs_{robot}")]
        procs[robot] = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for robot, proc in procs.items():
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, f"{robot}: {out}\n{err}"
    for robot in procs:
        names = bag_topics(tmp_path / robot)
        assert f"/{robot}/a1/policy_step" in names and f"/{robot}/a1/feedback/phase" in names
        # the recorder's defaults (a1-stack names no topics): every topic of the graph, the episode starts too
        assert {f"/{robot}/a1/sim/episode_start", f"/{robot}/a1/odom"} <= names, sorted(names)
        assert not any(n.startswith("/a1/") for n in names)  # nothing leaked into the root namespace
        other = "robot2" if robot == "robot1" else "robot1"
        assert not any(n.startswith(f"/{other}/") for n in names)  # nor from the other robot
        result = subprocess.run(
            [sys.executable, "-m", "a1_saliency.cli", "metrics", str(tmp_path / robot), "--task", "trot"],
            capture_output=True,
            text=True,
            timeout=120,
            cwd=ROOT,
        )
        assert result.returncode == 0, result.stderr
        assert f"{robot}: " in result.stdout  # one row of metrics for the bag
