"""A wait for a named peer (the recorder, the live saliency node) ends when that node takes the publisher's
messages, whatever QoS the graph reports for it; a reader under another name, or one whose QoS can never match,
does not end it."""

from __future__ import annotations

import time

import pytest
import rclpy
from a1_ros import ros_io
from a1_ros.testing import rclpy_context, ros_env
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

TOPIC = "joint_targets"


@pytest.fixture
def context(tmp_path, monkeypatch):
    env = ros_env(tmp_path)
    for key, value in env.items():
        if key.startswith("ROS_"):  # discovery on this host only, read at init
            monkeypatch.setenv(key, value)
    context = rclpy_context(env)
    yield context
    rclpy.try_shutdown(context=context)


def _settle(context, nodes, until, timeout_s: float = 10.0) -> None:
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not until():
        executor.spin_once(timeout_sec=0.05)
    executor.shutdown()


def _publisher(context, reliability=ReliabilityPolicy.RELIABLE):
    node = rclpy.create_node("a1_policy", namespace="/a1", context=context)
    return node, node.create_publisher(String, TOPIC, QoSProfile(depth=10, reliability=reliability))


def test_a_default_qos_reader_of_the_peers_name_ends_the_wait(context):
    node, pub = _publisher(context)
    recorder = rclpy.create_node("a1_recorder", namespace="/a1", context=context)
    recorder.create_subscription(String, f"/a1/{TOPIC}", lambda _: None, 10)
    peer = ros_io.full_node_name(node, "a1_recorder")
    _settle(context, [node, recorder], lambda: pub.get_subscription_count() >= 1)
    assert pub.get_subscription_count() == 1
    assert ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == []


def test_a_reader_under_another_name_or_one_that_cannot_match_does_not(context):
    node, pub = _publisher(context, ReliabilityPolicy.BEST_EFFORT)
    echo = rclpy.create_node("a1_echo", namespace="/a1", context=context)
    echo.create_subscription(String, f"/a1/{TOPIC}", lambda _: None, QoSProfile(depth=10))
    strict = rclpy.create_node("a1_recorder", namespace="/a1", context=context)
    strict.create_subscription(  # a reliable reader never matches a best-effort writer
        String, f"/a1/{TOPIC}", lambda _: None, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    )
    peer = ros_io.full_node_name(node, "a1_recorder")
    _settle(context, [node, echo, strict], lambda: len(node.get_subscriptions_info_by_topic(TOPIC)) >= 2)
    time.sleep(0.5)
    assert ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == [peer]


def test_an_empty_peer_name_is_refused(context):
    node, _ = _publisher(context)
    with pytest.raises(ValueError, match="recorder_node"):
        ros_io.full_node_name(node, "/")


def test_a_reader_that_can_never_match_is_not_waited_for(context):
    node, pub = _publisher(context, ReliabilityPolicy.BEST_EFFORT)
    recorder = rclpy.create_node("a1_recorder", namespace="/a1", context=context)
    recorder.create_subscription(
        String, f"/a1/{TOPIC}", lambda _: None, QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    )
    strict = rclpy.create_node("a1_echo", namespace="/a1", context=context)
    strict.create_subscription(
        String, f"/a1/{TOPIC}", lambda _: None, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    )
    peer = ros_io.full_node_name(node, "a1_recorder")
    _settle(context, [node, recorder, strict], lambda: len(node.get_subscriptions_info_by_topic(TOPIC)) >= 2)
    _settle(context, [node, recorder, strict], lambda: pub.get_subscription_count() >= 1)
    assert ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == []
