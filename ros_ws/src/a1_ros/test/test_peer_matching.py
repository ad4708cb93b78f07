"""A wait for a named peer (the recorder, the live saliency node) ends when that node takes the publisher's
messages, whatever QoS the graph reports for it; a reader under another name, or one whose QoS can never match,
does not end it, and one that can never match does not hold it."""

from __future__ import annotations

import time

import pytest
import rclpy
from a1_ros import ros_io
from a1_ros.testing import rclpy_context, ros_env
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

TOPIC = "joint_targets"
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def context(tmp_path):
    context = rclpy_context(ros_env(tmp_path))
    yield context
    rclpy.try_shutdown(context=context)


def _settle(context, nodes, until, timeout_s: float = 10.0) -> bool:
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not until():
        executor.spin_once(timeout_sec=0.05)
    executor.shutdown()
    return bool(until())


def _publisher(context, qos=RELIABLE):
    node = rclpy.create_node("a1_policy", namespace="/a1", context=context)
    return node, node.create_publisher(String, TOPIC, qos)


def _reader(context, name, qos):
    node = rclpy.create_node(name, namespace="/a1", context=context)
    node.create_subscription(String, f"/a1/{TOPIC}", lambda _: None, qos)
    return node


def test_a_default_qos_reader_of_the_peers_name_ends_the_wait(context):
    node, pub = _publisher(context)
    recorder = _reader(context, "a1_recorder", 10)
    peer = ros_io.full_node_name(node, "a1_recorder")
    assert _settle(context, [node, recorder], lambda: ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == [])
    assert pub.get_subscription_count() == 1


def test_a_reader_under_another_name_does_not(context):
    node, pub = _publisher(context, BEST_EFFORT)
    echo = _reader(context, "a1_echo", BEST_EFFORT)  # it matches, as `ros2 topic echo` would
    peer = ros_io.full_node_name(node, "a1_recorder")
    assert _settle(context, [node, echo], lambda: pub.get_subscription_count() >= 1)
    assert _settle(context, [node, echo], lambda: len(node.get_subscriptions_info_by_topic(TOPIC)) >= 1)
    assert ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == [peer]


def test_a_peer_whose_qos_cannot_match_does_not(context):
    node, pub = _publisher(context, BEST_EFFORT)
    strict = _reader(context, "a1_recorder", RELIABLE)  # a reliable reader never matches a best-effort writer
    peer = ros_io.full_node_name(node, "a1_recorder")
    assert _settle(context, [node, strict], lambda: len(node.get_subscriptions_info_by_topic(TOPIC)) >= 1)
    time.sleep(0.5)
    assert ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == [peer]


@pytest.mark.parametrize(
    "never", [RELIABLE, QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT, deadline=Duration(seconds=1))]
)
def test_a_reader_that_can_never_match_is_not_waited_for(context, never):
    node, pub = _publisher(context, BEST_EFFORT)
    recorder = _reader(context, "a1_recorder", BEST_EFFORT)
    other = _reader(context, "a1_echo", never)  # asks for what the writer does not offer: reliability, a deadline
    peer = ros_io.full_node_name(node, "a1_recorder")
    nodes = [node, recorder, other]
    assert _settle(context, nodes, lambda: len(node.get_subscriptions_info_by_topic(TOPIC)) >= 2)
    assert _settle(context, nodes, lambda: ros_io.peers_not_taking(node, pub, TOPIC, [peer]) == [])


def test_an_empty_peer_name_is_refused(context):
    node, _ = _publisher(context)
    with pytest.raises(ValueError, match="recorder_node"):
        ros_io.full_node_name(node, "/")
