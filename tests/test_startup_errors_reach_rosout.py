"""A node refused at start says why on /rosout too (what rqt_console and a recorder of /rosout read), not only on
its console: rcl publishes a log line to /rosout only when the logger belongs to a live node."""

from __future__ import annotations

import subprocess
import time

import pytest

from tests.graph_helpers import node_cmd, rclpy_context, ros_env

pytestmark = pytest.mark.slow  # DDS processes

FATAL = 50  # rcl_interfaces/msg/Log.FATAL


@pytest.mark.parametrize(
    ("module", "args", "name", "phrase"),
    [
        ("a1_policy.policy_node", ["-p", "policy:=/nonexistent/policy"], "a1_policy", "is not a policy folder"),
        ("a1_sim.sim_node", ["-p", "mode:=sideways"], "a1_sim", "sideways"),
    ],
)
def test_a_refused_node_logs_its_reason_on_rosout(tmp_path, module, args, name, phrase):
    import rclpy
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    env = ros_env(tmp_path)
    logs: list = []
    context = rclpy_context(env)
    node = rclpy.create_node("rosout_reader", context=context)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(Log, "/rosout", logs.append, qos)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        proc = subprocess.Popen(node_cmd(module, *args), env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        end = time.monotonic() + 60
        while proc.poll() is None and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)
        for _ in range(25):
            executor.spin_once(timeout_sec=0.02)
        output = proc.stdout.read().decode(errors="replace") if proc.stdout else ""
        assert proc.returncode == 2, output
    finally:
        rclpy.try_shutdown(context=context)
    fatal = [log for log in logs if log.level == FATAL and phrase in log.msg]
    assert len(fatal) == 1 and fatal[0].name == name, [(log.name, log.msg) for log in logs]
    assert output.count(phrase) == 1 and "already registered" not in output  # and on the console, once, alone
