"""LeanExecutor: the stack's executor runs every kind of callback rclpy's does, in one process."""

from __future__ import annotations

import random
import threading
import time

import pytest

rclpy = pytest.importorskip("rclpy")

from a1_msgs.msg import FeedbackState  # noqa: E402
from a1_ros.lean_executor import LeanExecutor  # noqa: E402
from rclpy.executors import ExternalShutdownException  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402


@pytest.fixture
def context(monkeypatch, tmp_path):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=random.randint(101, 200))
    yield ctx
    rclpy.try_shutdown(context=ctx)


def spin_until(executor: LeanExecutor, predicate, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=0.05)
    return predicate()


def test_subscriptions_timers_services_and_clients_run(context):
    node = rclpy.create_node("lean_test", context=context)
    executor = LeanExecutor(context)
    executor.add_node(node)
    typed, raw, ticks = [], [], []
    qos = QoSProfile(depth=50)
    node.create_subscription(FeedbackState, "/lean/state", typed.append, qos)
    node.create_subscription(FeedbackState, "/lean/state", raw.append, qos, raw=True)
    node.create_timer(0.01, lambda: ticks.append(time.monotonic()))
    calls = []
    node.create_service(
        Trigger, "/lean/trigger", lambda req, res: (calls.append(req), setattr(res, "success", True), res)[-1]
    )
    client = node.create_client(Trigger, "/lean/trigger")
    pub = node.create_publisher(FeedbackState, "/lean/state", qos)
    assert spin_until(executor, lambda: pub.get_subscription_count() == 2)
    for step in range(20):  # a burst: several messages wait in each queue, all are taken in order
        pub.publish(FeedbackState(name="phase", step=step, values=[0.1 * step, 1.0]))
    assert spin_until(executor, lambda: len(typed) == 20 and len(raw) == 20)
    assert [m.step for m in typed] == list(range(20))
    assert [deserialize_message(b, FeedbackState).step for b in raw] == list(range(20))
    assert typed[3].values[0] == pytest.approx(0.3) and isinstance(raw[0], bytes)
    assert spin_until(executor, lambda: len(ticks) >= 5)
    assert client.wait_for_service(timeout_sec=10)
    future = client.call_async(Trigger.Request())
    assert spin_until(executor, future.done)
    assert future.result().success and len(calls) == 1
    node.destroy_node()


def test_spin_ends_on_shutdown_and_on_context_shutdown(context):
    node = rclpy.create_node("lean_stop", context=context)
    executor = LeanExecutor(context)
    executor.add_node(node)
    done = threading.Event()
    thread = threading.Thread(target=lambda: (executor.spin(), done.set()), daemon=True)
    thread.start()
    time.sleep(0.2)
    assert not done.is_set()
    executor.shutdown()
    assert done.wait(2.0)  # the wake-up guard ends a wait that would block forever

    second = LeanExecutor(context)
    second.add_node(node)
    raised = []

    def spin_second() -> None:
        try:
            second.spin()
        except ExternalShutdownException as err:
            raised.append(err)

    thread = threading.Thread(target=spin_second, daemon=True)
    thread.start()
    time.sleep(0.2)
    rclpy.try_shutdown(context=context)
    thread.join(2.0)
    assert not thread.is_alive()
    node.destroy_node()


def test_entities_added_while_spinning_are_served(context):
    node = rclpy.create_node("lean_late", context=context)
    executor = LeanExecutor(context)
    executor.add_node(node)
    executor.spin_once(timeout_sec=0.01)
    late = []
    node.create_timer(0.01, lambda: late.append(1))  # after the wait set was built
    assert spin_until(executor, lambda: len(late) >= 2)
    node.destroy_node()
