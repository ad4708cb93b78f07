"""Streaming topics hold no backlog for late joiners: a `ros2 topic echo` started on a running graph gets at
most the latest /a1/feedback_states, nothing old on the per-state feedback topics or the policy steps, while
commands stay latched."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from tests.graph_helpers import REALTIME_CONFIG, ROOT, ros_env, wobbly_policy

pytestmark = pytest.mark.slow


def test_a_late_subscriber_gets_no_old_feedback_or_policy_steps(tmp_path):
    policy = wobbly_policy(tmp_path / "policy")
    env = ros_env(tmp_path)
    cmd = [sys.executable, "-m", "a1_bringup.stack", "run", str(REALTIME_CONFIG), "--policy", str(policy)]
    cmd += ["--duration", "14", "--log-dir", str(tmp_path / "logs")]
    stack = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(8.0)  # the graph has been stepping for several seconds: a deep history would be full
        probe = [sys.executable, str(ROOT / "tests/late_subscriber.py"), "--listen", "2.5"]
        probe += ["--topic", "feedback", "/a1/feedback/gravity_vector", "--topic", "policy_step", "/a1/policy_step"]
        probe += ["--topic", "feedback_states", "/a1/feedback_states"]
        probe += ["--topic", "joint_targets", "/a1/joint_targets"]
        result = subprocess.run(probe, env=env, capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, result.stdout + result.stderr
        seen = json.loads(result.stdout.strip().splitlines()[-1])
    finally:
        stack.terminate()
        out, _ = stack.communicate(timeout=60)
    feedback, bundle, steps, targets = (
        seen[t] for t in ("/a1/feedback/gravity_vector", "/a1/feedback_states", "/a1/policy_step", "/a1/joint_targets")
    )
    assert feedback["received"] >= 20 and steps["received"] >= 20, (seen, out[-2000:])  # live, at 25 Hz
    assert bundle["received"] >= 20 and bundle["old"] <= 1, seen  # depth-1 latched: the latest sample at most
    assert feedback["old"] == 0, seen  # streamed, written only while subscribed: nothing kept from before
    assert steps["old"] == 0, seen  # volatile: nothing from before the subscriber joined
    assert targets["received"] >= 20, seen
