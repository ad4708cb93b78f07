"""Bags are read as rosbag2 wrote them: the files metadata.yaml lists, in order; corrupt chunks are
skipped and named, never silently; a file that is not MCAP says so. Real bags written to disk."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml
from a1_bag.bagfile import METADATA, BagError, BagWriter, deserialize, read_messages
from a1_core.typestore import a1_msgs_dir
from a1_msgs.msg import JointTargets
from rclpy.serialization import serialize_message

TOPIC = "/a1/joint_targets"


def _write(folder, steps: range, chunk_size: int = 1 << 20):
    writer = BagWriter(folder, chunk_size=chunk_size)
    writer.add_topic(TOPIC, "a1_msgs/msg/JointTargets")
    for step in steps:
        msg = JointTargets(joint_names=["j"] * 12, position=[0.01 * step] * 12, step=step)
        writer.write(TOPIC, serialize_message(msg), log_time_ns=step * 40_000_000)
    writer.close()
    return folder


def _steps(messages) -> list[int]:
    return [deserialize(m).step for m in messages]


def _split_bag(tmp_path):
    """One bag folder in two files, as `ros2 bag record --max-bag-size` leaves it."""
    first, second = _write(tmp_path / "a", range(0, 50)), _write(tmp_path / "b", range(50, 100))
    bag = tmp_path / "bag"
    bag.mkdir()
    shutil.copy(first / "a_0.mcap", bag / "bag_0.mcap")
    shutil.copy(second / "b_0.mcap", bag / "bag_1.mcap")
    info = yaml.safe_load((first / METADATA).read_text())
    info["rosbag2_bagfile_information"]["relative_file_paths"] = ["bag_0.mcap", "bag_1.mcap"]
    info["rosbag2_bagfile_information"]["message_count"] = 100
    (bag / METADATA).write_text(yaml.safe_dump(info))
    return bag


def test_a_split_bag_is_read_whole_in_the_listed_order(tmp_path):
    messages, report = read_messages(_split_bag(tmp_path))
    assert _steps(messages) == list(range(100)) and not report.warnings


def test_an_unlisted_mcap_file_in_the_folder_changes_nothing(tmp_path):
    bag = _split_bag(tmp_path)
    _write(tmp_path / "other", range(1000, 1010))
    shutil.copy(tmp_path / "other" / "other_0.mcap", bag / "zz_extra.mcap")
    messages, report = read_messages(bag)
    assert _steps(messages) == list(range(100))
    assert any("zz_extra.mcap" in w and "not listed" in w for w in report.warnings)


def test_a_listed_file_that_is_missing_is_an_error(tmp_path):
    bag = _split_bag(tmp_path)
    (bag / "bag_1.mcap").unlink()
    with pytest.raises(BagError, match="lists bag_1.mcap, which the folder lacks"):
        read_messages(bag)


def test_without_metadata_every_file_is_read_by_start_time_with_a_warning(tmp_path):
    bag = _split_bag(tmp_path)
    (bag / METADATA).unlink()
    (bag / "bag_0.mcap").rename(bag / "z_first.mcap")  # the name order is now the wrong order
    messages, report = read_messages(bag)
    assert _steps(messages) == list(range(100))
    assert any("no metadata.yaml" in w for w in report.warnings)


def _first_chunk_payload_offset(path) -> int:
    """Somewhere inside the first chunk's records (past its 8-byte magic and the header record)."""
    data = path.read_bytes()
    opcode_chunk = 0x06
    offset = 8
    while data[offset] != opcode_chunk:
        length = int.from_bytes(data[offset + 1 : offset + 9], "little")
        offset += 9 + length
    return offset + 9 + 8 * 4 + 4 + 200  # past the chunk's fixed fields and into its records


def test_a_corrupt_chunk_is_skipped_and_named_and_the_rest_is_used(tmp_path):
    bag = _write(tmp_path / "bag", range(0, 300), chunk_size=4096)  # many small chunks
    file = bag / "bag_0.mcap"
    data = bytearray(file.read_bytes())
    data[_first_chunk_payload_offset(file)] ^= 0xFF
    file.write_bytes(bytes(data))
    messages, report = read_messages(bag)
    steps = _steps(messages)
    assert report.corrupt_chunks == 1
    (warning,) = [w for w in report.warnings if "corrupt chunk" in w]
    assert "from 0.000 s" in warning  # the first chunk: the messages logged from t = 0
    assert 0 < len(steps) < 300 and steps == list(range(300 - len(steps), 300))  # only the first chunk lost
    assert steps[-1] == 299  # the channel defined in the lost chunk came back from the summary


def test_a_file_that_is_not_mcap_says_so(tmp_path):
    fake = tmp_path / "notes.mcap"
    fake.write_text("these are my notes, not a bag\n" * 10)
    with pytest.raises(BagError, match="not an MCAP file"):
        read_messages(fake)
    cmd = [sys.executable, "-m", "a1_saliency.cli", "analyze", str(fake), "--policy", "policies/seeded/trot_full"]
    cmd += ["--out", str(tmp_path / "out")]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "not an MCAP file" in result.stderr + result.stdout
    assert not (tmp_path / "out").exists()  # no half-written output


def test_a_killed_writer_loses_at_most_one_flush_period_of_log_time(tmp_path):
    """In lockstep the sim runs faster than real time: flushing by wall time alone would lose seconds of
    sim time to a SIGKILL. Here 20 s of log time are written in well under a second of wall time; a copy
    of the file taken before close (what a SIGKILL leaves) still holds all but the last 0.5 s."""
    writer = BagWriter(tmp_path / "bag", flush_period=0.5)
    writer.add_topic(TOPIC, "a1_msgs/msg/JointTargets")
    for step in range(2000):  # 10 ms of log time each
        msg = JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=step)
        writer.write(TOPIC, serialize_message(msg), log_time_ns=step * 10_000_000)
    killed = tmp_path / "killed"
    shutil.copytree(tmp_path / "bag", killed)  # the files as they are on disk now
    writer.close()
    messages, report = read_messages(killed)
    assert not report.finalised
    assert max(m.log_time_ns for m in messages) >= 19.99e9 - 0.5e9


def test_a_split_file_begun_as_the_writer_died_loses_nothing_else(tmp_path):
    """A SIGKILL just after a split can leave the newest listed file empty: the earlier files are still read."""
    bag = _split_bag(tmp_path)
    info_path = bag / METADATA
    info = yaml.safe_load(info_path.read_text())
    info["rosbag2_bagfile_information"]["relative_file_paths"].append("bag_2.mcap")
    info_path.write_text(yaml.safe_dump(info))
    (bag / "bag_2.mcap").write_bytes(b"")
    messages, report = read_messages(bag)
    assert _steps(messages) == list(range(100)) and not report.finalised
    assert any("bag_2.mcap is empty" in w for w in report.warnings)


# a1_msgs/SensorSamples as it was before episode_start_ns (f16c4ce): a real earlier layout, so a bag recorded then
OLD_SAMPLES = "\n".join(
    line
    for line in (a1_msgs_dir() / "SensorSamples.msg").read_text().splitlines()
    if not line.startswith("int64 episode_start_ns")
)
SAMPLES = "a1_msgs/msg/SensorSamples"


def _old_samples_bag(folder, monkeypatch, stamps=(2_000_000, 4_000_000)):
    """A bag whose SensorSamples schema and bytes are the older layout's, as a recorder of that time wrote them."""
    from a1_bag import bagfile
    from a1_core.sensor_samples import SAMPLE_FIELDS
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    old = get_typestore(Stores.ROS2_JAZZY)
    old.register(get_types_from_msg(OLD_SAMPLES, SAMPLES))
    old_text, _ = old.generate_msgdef(SAMPLES, ros_version=2)
    monkeypatch.setattr(bagfile, "message_definition", lambda name: old_text if name == SAMPLES else "")
    Header, Time = old.types["std_msgs/msg/Header"], old.types["builtin_interfaces/msg/Time"]
    fields = {
        name: np.arange(len(stamps) * width, dtype=np.float64) + 0.5 * (i + 1)
        for i, (name, width) in enumerate(SAMPLE_FIELDS)
    }
    msg = old.types[SAMPLES](
        header=Header(stamp=Time(sec=0, nanosec=stamps[-1]), frame_id="base"),
        stamp_ns=np.array(stamps, dtype=np.int64),
        **fields,
    )
    writer = BagWriter(folder)
    writer.add_topic("/a1/sensor_samples", SAMPLES, type_hash="RIHS01_" + "0" * 64)
    writer.write("/a1/sensor_samples", bytes(old.serialize_cdr(msg, SAMPLES)), log_time_ns=stamps[-1])
    writer.close()
    monkeypatch.undo()
    return folder, fields


def test_a_message_recorded_with_an_older_definition_decodes_by_the_definition_the_bag_stored(tmp_path, monkeypatch):
    bag, fields = _old_samples_bag(tmp_path / "old", monkeypatch)
    (message,), _ = read_messages(bag)
    decoded = deserialize(message)
    assert list(decoded.stamp_ns) == [2_000_000, 4_000_000]
    for name, values in fields.items():
        np.testing.assert_array_equal(getattr(decoded, name), values)


def test_the_player_refuses_to_replay_a_topic_recorded_with_another_definition(tmp_path, monkeypatch, capsys):
    from a1_bag_transport import player_node

    bag, _ = _old_samples_bag(tmp_path / "old", monkeypatch)
    with pytest.raises(SystemExit) as stop:
        player_node.main(["a1-play", str(bag)])
    assert stop.value.code == 2
    said = capsys.readouterr().err
    assert "/a1/sensor_samples" in said and "--topics" in said


def test_a_bag_recorded_with_the_installed_definitions_is_not_taken_for_another(tmp_path):
    from a1_bag.bagfile import definition_changed

    messages, _ = read_messages(_write(tmp_path / "bag", range(3)))
    assert messages and messages[0].definition and not any(definition_changed(m) for m in messages)


@pytest.mark.parametrize(
    ("flags", "reason"),
    [
        (["--rate", "nan"], "nan is not a finite number"),
        (["--rate", "0"], "0: give a number above 0"),
        (["--start-offset", "nan"], "nan is not a finite number"),
        (["--clock", "inf"], "inf is not a finite number"),
        (["--clock", "0"], "0: give a number above 0"),
        (["--wait-subscribers", "-1"], "-1: give 0 or more"),
    ],
)
def test_the_player_refuses_numbers_it_cannot_play_by(tmp_path, flags, reason, capsys):
    """One error line naming the flag and why, with argparse's usage line above it, and exit code 2."""
    from a1_bag_transport import player_node

    with pytest.raises(SystemExit) as stop:
        player_node.main(["a1-play", str(_write(tmp_path / "bag", range(3))), *flags])
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert stop.value.code == 2 and error.startswith("a1-play: error: argument") and flags[0] in error
    assert error.endswith(reason)


def test_the_recorder_refuses_an_output_it_cannot_create_in_one_line(tmp_path, capfd):
    from a1_bag_transport import recorder_node

    (tmp_path / "taken").write_text("a file where the bag folder would go")
    with pytest.raises(SystemExit) as stop:
        recorder_node.main(["a1-record", "-o", str(tmp_path / "taken" / "bag")])
    assert stop.value.code == 2
    said = capfd.readouterr()
    assert "cannot create the bag" in said.out + said.err and "Traceback" not in said.out + said.err


@pytest.mark.parametrize("mode", ["FILE", "MESSAGE"])
def test_a_compressed_bag_recorded_elsewhere_is_read_whole(tmp_path, mode):
    """`ros2 bag record --compression-mode file|message --compression-format zstd` (here written by rosbags, an
    implementation of rosbag2's formats): a complete bag is read as rosbag2's readers read it. Before, the
    file-compressed one was refused as "not an MCAP file" and the message-compressed one as "not CDR-encoded"."""
    from a1_core.typestore import typestore
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.writer import CompressionFormat, CompressionMode

    bag = tmp_path / "bag"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode[mode], CompressionFormat.ZSTD)
    with writer:
        connection = writer.add_connection(TOPIC, "a1_msgs/msg/JointTargets", typestore=typestore())
        for step in range(30):
            msg = JointTargets(joint_names=["j"] * 12, position=[0.01 * step] * 12, step=step)
            writer.write(connection, step * 40_000_000, bytes(serialize_message(msg)))
    messages, report = read_messages(bag)
    assert _steps(messages) == list(range(30)) and not report.warnings and report.finalised
    assert messages[0].definition  # the stored definition comes with each message
    assert read_messages(bag, {"/not_recorded"})[0] == []  # (rosbags reads an empty selection as "all")


def test_a_compressed_bag_that_yields_fewer_messages_than_it_lists_is_refused(tmp_path):
    """rosbags trusts a file's summary without its CRC (a flipped byte there lost messages silently): what it
    reads is counted against the bag's own count, and a shortfall is one error line, never a short result."""
    from a1_core.typestore import typestore
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.writer import CompressionFormat, CompressionMode

    bag = tmp_path / "bag"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.FILE, CompressionFormat.ZSTD)
    with writer:
        connection = writer.add_connection(TOPIC, "a1_msgs/msg/JointTargets", typestore=typestore())
        for step in range(30):
            msg = JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=step)
            writer.write(connection, step * 40_000_000, bytes(serialize_message(msg)))
    info = yaml.safe_load((bag / METADATA).read_text())
    info["rosbag2_bagfile_information"]["topics_with_message_count"][0]["message_count"] = 31
    (bag / METADATA).write_text(yaml.safe_dump(info))
    with pytest.raises(BagError, match="30 of 31"):
        read_messages(bag)
