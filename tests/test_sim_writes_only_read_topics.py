"""The simulator writes the sample batch always, and each other sensor topic, ground truth and /tf only while
something subscribes to it: a write to nobody still costs the node 0.04-0.1 ms, and the realtime graph's answer
waits behind the simulator's writes."""

from __future__ import annotations

import time

import pytest
from graph_helpers import ros_in_this_process


@pytest.fixture
def sim_node(tmp_path):
    with ros_in_this_process(tmp_path, ["--ros-args", "-p", "mode:=realtime"]):
        from a1_sim.sim_node import SimNode

        node = SimNode()
        node.start_episode()
        yield node
        node.sim.close()
        node.destroy_node()


def test_only_the_batch_and_the_topics_someone_reads_are_written(sim_node):
    from a1_ros import ros_io

    node = sim_node
    writes: dict[str, int] = {}
    publishers = {
        "samples": node.pub_samples,
        "joints": node.pub_joints,
        "imu": node.pub_imu,
        "contacts": node.pub_contacts,
        "clock": node.pub_clock,
        "odom": node.pub_odom,
        "truth_odom": node.pub_gt_odom,
        "truth_feet": node.pub_gt_feet,
        "tf": node.pub_tf,
    }
    for name, pub in publishers.items():
        original = pub.publish

        def counting(msg, name=name, original=original):
            writes[name] = writes.get(name, 0) + 1
            original(msg)

        pub.publish = counting  # type: ignore[method-assign]
    read = (node.pub_clock, node.pub_gt_feet, node.pub_tf)
    readers = [
        node.create_subscription(pub.msg_type, pub.topic_name, lambda _: None, ros_io.SENSOR_INPUT_QOS, raw=True)
        for pub in read
    ]
    deadline = time.monotonic() + 10
    while any(pub.get_subscription_count() == 0 for pub in read) and time.monotonic() < deadline:
        time.sleep(0.01)
    for _ in range(node.config.ticks_per_control // node.ticks_per_publish):  # one control period, realtime
        node.sim.advance(node.ticks_per_publish)
        raw = node.read_sample()
        node.publish_samples()
        node.publish_sample(raw)
    samples = node.config.ticks_per_control // node.ticks_per_publish
    truth = node.config.ticks_per_control // node.ticks_per_truth
    assert writes == {"samples": samples, "clock": samples, "truth_feet": truth, "tf": 1}
    for reader in readers:
        node.destroy_subscription(reader)
