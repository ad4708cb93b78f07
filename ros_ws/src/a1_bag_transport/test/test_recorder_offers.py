"""The recorder stores each publisher's offer as `ros2 bag record` does: by the names rmw reports, with what
discovery cannot tell (a remote publisher's history and depth) as `unknown` and 0, and also for a topic whose
publisher never sends (rosbag2 takes the offers when it subscribes, not at the first message)."""

from __future__ import annotations

import time

import pytest
import yaml
from a1_ros.testing import ros_in_this_process

pytestmark = pytest.mark.slow  # DDS discovery in the test process


@pytest.fixture
def ros_context(tmp_path):
    with ros_in_this_process(tmp_path):
        yield


def test_a_silent_publishers_offer_is_recorded_as_discovery_reports_it(ros_context, tmp_path):
    from a1_bag.bagfile import METADATA
    from a1_bag_transport.recorder_node import RecorderNode
    from a1_ros import ros_io
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import String

    talker = Node("silent_talker")
    talker.create_publisher(String, "/silent", ros_io.COMMAND_QOS)  # reliable, transient local; never publishes
    recorder = RecorderNode(str(tmp_path / "bag"), ["/silent"])
    executor = SingleThreadedExecutor()
    executor.add_node(talker)
    executor.add_node(recorder)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not recorder.writer.topics.get("/silent", None):
        executor.spin_once(timeout_sec=0.1)
    for _ in range(10):  # a few more discovery rounds
        executor.spin_once(timeout_sec=0.1)
    recorder.close()
    info = yaml.safe_load((tmp_path / "bag" / METADATA).read_text())["rosbag2_bagfile_information"]
    (topic,) = info["topics_with_message_count"]
    assert topic["message_count"] == 0
    (offer,) = topic["topic_metadata"]["offered_qos_profiles"]
    assert offer["reliability"] == "reliable" and offer["durability"] == "transient_local"
    assert offer["history"] == "unknown" and offer["depth"] == 0
    recorder.destroy_node()
    talker.destroy_node()
