"""Bags the project writes open with the libraries that implement rosbag2's formats (rosbags, mcap), laid out
as `ros2 bag record -s mcap` leaves them in Jazzy: complete offered-QoS profiles, RIHS01 type hashes, the
rosbag2 metadata record inside the MCAP file."""

from __future__ import annotations

import pytest
import yaml
from a1_bag.bagfile import METADATA, BagWriter, qos_profile
from a1_core.typestore import typestore
from a1_msgs.msg import JointTargets
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2 import Reader

from tests.graph_helpers import LOCKSTEP_CONFIG, ros_env, stack_run, wobbly_policy


def _check_opens_everywhere(bag) -> dict[str, list]:
    """Every message through rosbags' AnyReader and typestore; the MCAP file through mcap's CRC-checked reader;
    metadata.yaml through rosbags' rosbag2 parser. Returns the decoded messages by topic."""
    decoded: dict[str, list] = {}
    with AnyReader([bag], default_typestore=typestore()) as reader:
        for connection, _, raw in reader.messages():
            decoded.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
    with Reader(bag) as reader:  # metadata.yaml, as rosbag2's own format describes it
        for connection in reader.connections:
            assert connection.digest.startswith("RIHS01_")
            assert connection.digest == typestore().hash_rihs01(connection.msgtype)
    info = yaml.safe_load((bag / METADATA).read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    per_file = {f["path"]: f["message_count"] for f in info["files"]}
    assert sum(per_file.values()) == info["message_count"]
    for name in info["relative_file_paths"]:
        with open(bag / name, "rb") as stream:
            reader = make_reader(stream, validate_crcs=True)
            summary = reader.get_summary()
            assert summary is not None and summary.statistics.message_count == per_file[name]
            for channel in summary.channels.values():
                assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
                assert "offered_qos_profiles" in channel.metadata
            records = {m.name: m.metadata for m in reader.iter_metadata()}
            assert records["rosbag2"]["ROS_DISTRO"] == "jazzy"  # rosbag2's reader logs an error without it
            inner = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
            assert inner["version"] == 9 and name in inner["relative_file_paths"]
            assert sum(1 for _ in reader.iter_messages()) == per_file[name]
    return decoded


def test_a_written_bag_opens_with_rosbags_and_mcap(tmp_path):
    bag = tmp_path / "bag"
    writer = BagWriter(bag)
    offer = qos_profile(reliable=True, transient_local=True, depth=10)
    writer.add_topic("/a1/joint_targets", "a1_msgs/msg/JointTargets", [offer])
    for step in range(20):
        msg = JointTargets(joint_names=["j"] * 12, position=[0.1 * step] * 12, step=step)
        writer.write("/a1/joint_targets", serialize_message(msg), step * 40_000_000)
    writer.close()
    decoded = _check_opens_everywhere(bag)
    assert [m.step for m in decoded["/a1/joint_targets"]] == list(range(20))
    with Reader(bag) as reader:
        (qos,) = reader.connections[0].ext.offered_qos_profiles
        assert qos.reliability == QosReliability.RELIABLE and qos.durability == QosDurability.TRANSIENT_LOCAL
        assert qos.depth == 10


@pytest.mark.slow
def test_a_recorded_stack_bag_opens_with_rosbags_and_carries_each_publishers_offer(tmp_path):
    policy = wobbly_policy(tmp_path / "policy")
    bag = tmp_path / "bag"
    result = stack_run(
        ros_env(tmp_path), str(LOCKSTEP_CONFIG), "--policy", str(policy), "--duration", "1", "--record", str(bag)
    )
    assert result.returncode == 0, result.stdout + result.stderr
    decoded = _check_opens_everywhere(bag)
    assert len(decoded["/a1/policy_step"]) >= 25 and len(decoded["/a1/joint_targets"]) >= 25
    with Reader(bag) as reader:
        offers = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    (targets,) = offers["/a1/joint_targets"]  # one publisher: the policy node, reliable and latched
    assert targets.reliability == QosReliability.RELIABLE and targets.durability == QosDurability.TRANSIENT_LOCAL
    # discovery does not carry a publisher's history or depth: rosbag2 records them as unknown and 0
    assert targets.history == QosHistory.UNKNOWN and targets.depth == 0
    (joint_states,) = offers["/a1/joint_states"]  # the simulator's sensor stream: best effort
    assert joint_states.reliability == QosReliability.BEST_EFFORT


def test_a_split_bag_opens_whole_with_rosbags_and_each_file_with_mcap(tmp_path):
    """--max-bag-duration: 3.5 s of log time in 1 s files, each a complete MCAP file, all listed in metadata.yaml."""
    from a1_bag.bagfile import read_messages

    bag = tmp_path / "bag"
    writer = BagWriter(bag, max_bag_duration=1.0)
    writer.add_topic("/a1/joint_targets", "a1_msgs/msg/JointTargets", [qos_profile(True, True, 10)])
    for step in range(88):  # 40 ms apart: 3.48 s
        msg = JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=step)
        writer.write("/a1/joint_targets", serialize_message(msg), step * 40_000_000)
    writer.close()
    info = yaml.safe_load((bag / METADATA).read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == [f"bag_{i}.mcap" for i in range(4)]
    assert [f["message_count"] for f in info["files"]] == [25, 25, 25, 13]
    decoded = _check_opens_everywhere(bag)
    assert [m.step for m in decoded["/a1/joint_targets"]] == list(range(88))
    messages, report = read_messages(bag)
    assert len(messages) == 88 and not report.warnings


def test_a_bag_split_by_size_opens_whole_and_lists_every_file(tmp_path):
    """--max-bag-size: a new file once the open one holds that many bytes, as rosbag2 splits."""
    bag = tmp_path / "bag"
    writer = BagWriter(bag, max_bag_size=4096, chunk_size=1024)
    writer.add_topic("/a1/joint_targets", "a1_msgs/msg/JointTargets", [qos_profile(True, True, 10)])
    for step in range(200):
        msg = JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=step)
        writer.write("/a1/joint_targets", serialize_message(msg), step * 40_000_000)
    writer.close()
    info = yaml.safe_load((bag / METADATA).read_text())["rosbag2_bagfile_information"]
    assert len(info["relative_file_paths"]) > 2
    for name in info["relative_file_paths"][:-1]:  # each closed once it passed the size (plus its summary)
        assert (bag / name).stat().st_size >= 4096
    decoded = _check_opens_everywhere(bag)
    assert [m.step for m in decoded["/a1/joint_targets"]] == list(range(200))


def test_the_bench_bag_maker_writes_a_bag_that_opens_everywhere(tmp_path):
    from bench.bagmaker import write_rollout_bag
    from tests.graph_helpers import wobbly_policy

    bag = tmp_path / "bag"
    write_rollout_bag(wobbly_policy(tmp_path / "policy"), bag, steps=3)
    decoded = _check_opens_everywhere(bag)
    assert len(decoded["/a1/policy_step"]) == 3
    with Reader(bag) as reader:
        assert all(len(c.ext.offered_qos_profiles) == 1 for c in reader.connections)
