"""Parameters as ROS users expect: every one described, those read only at start refused by `ros2 param set`
(read-only descriptors), ranges enforced, and a run-time parameter that takes effect at once."""

from __future__ import annotations

import time

import pytest
from a1_core.layouts import Layout

from tests.graph_helpers import Procs, node_cmd, rclpy_context, ros_env, wait_for, wobbly_policy

pytestmark = pytest.mark.slow
UNBOUNDED = {"sim.seed"}  # numbers with no range that means anything


def test_parameters_are_described_read_only_where_read_at_start_and_ranged(tmp_path):
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, ListParameters, SetParameters

    policy = wobbly_policy(tmp_path / "policy", Layout(("gravity_vector",), False))
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    context = rclpy_context(env)
    try:
        procs.start("policy", node_cmd("a1_policy.policy_node", "-p", f"policy:={policy}"))
        procs.start("estimator", node_cmd("a1_policy.estimator_node"))
        procs.start("sim", node_cmd("a1_sim.sim_node", "-p", "wait_for_subscribers:=5", "-p", "wait_timeout:=600.0"))
        node = rclpy.create_node("param_client", context=context)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)

        def call(service_type, name, request):
            client = node.create_client(service_type, name)
            assert client.wait_for_service(timeout_sec=60), name
            future = client.call_async(request)
            executor.spin_until_future_complete(future, timeout_sec=30)
            return future.result()

        for node_name, writable in (("/a1_policy", {"stale_periods"}), ("/a1_estimator", set()), ("/a1_sim", set())):
            names = call(ListParameters, f"{node_name}/list_parameters", ListParameters.Request()).result.names
            names = [n for n in names if n not in ("use_sim_time", "start_type_description_service")]
            assert len(names) >= 3
            descriptors = call(
                DescribeParameters, f"{node_name}/describe_parameters", DescribeParameters.Request(names=names)
            ).descriptors
            for d in descriptors:
                assert d.description, f"{node_name} {d.name} has no description"
                assert d.read_only == (d.name not in writable), f"{node_name} {d.name}"
                if d.type in (ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_INTEGER) and d.name not in (
                    UNBOUNDED
                ):
                    assert d.floating_point_range or d.integer_range, f"{node_name} {d.name} has no range"

        def set_param(name: str, value: ParameterValue):
            request = SetParameters.Request(parameters=[Parameter(name=name, value=value)])
            return call(SetParameters, "/a1_policy/set_parameters", request).results[0]

        refused = set_param("policy", ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="/elsewhere"))
        assert not refused.successful and "read-only" in refused.reason
        too_small = set_param("stale_periods", ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.0))
        assert not too_small.successful
        accepted = set_param("stale_periods", ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=10.0))
        assert accepted.successful
        assert wait_for(lambda: "stale limit now 0.400 s" in procs.log("policy"), 20), procs.log("policy")
        time.sleep(0.1)
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
