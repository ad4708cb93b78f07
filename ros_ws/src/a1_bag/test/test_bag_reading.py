"""Bags are read as rosbag2 wrote them: the files metadata.yaml lists, in order; corrupt chunks are
skipped and named, never silently; a file that is not MCAP says so. Real bags written to disk."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from a1_bag.bagfile import METADATA, BagError, BagWriter, deserialize, read_messages
from a1_core.typestore import typestore

TOPIC = "/a1/joint_targets"
TARGETS = "a1_msgs/msg/JointTargets"
STORE = typestore()  # the bags are written without ROS, as a1_bag reads them


def _targets(step: int, position: float) -> bytes:
    """The CDR bytes of a JointTargets message for `step`, every joint at `position`."""
    header = STORE.types["std_msgs/msg/Header"](STORE.types["builtin_interfaces/msg/Time"](0, 0), "")
    msg = STORE.types[TARGETS](header, ["j"] * 12, np.full(12, position), step, False)
    return bytes(STORE.serialize_cdr(msg, TARGETS))


def _write(folder, steps: range, chunk_size: int = 1 << 20):
    writer = BagWriter(folder, chunk_size=chunk_size)
    writer.add_topic(TOPIC, TARGETS)
    for step in steps:
        writer.write(TOPIC, _targets(step, 0.01 * step), log_time_ns=step * 40_000_000)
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
    info = yaml.safe_load((first / METADATA).read_text())["rosbag2_bagfile_information"]
    second_file = yaml.safe_load((second / METADATA).read_text())["rosbag2_bagfile_information"]["files"][0]
    info["relative_file_paths"] = ["bag_0.mcap", "bag_1.mcap"]
    info["files"] = [{**info["files"][0], "path": "bag_0.mcap"}, {**second_file, "path": "bag_1.mcap"}]
    info["message_count"] = 100
    info["topics_with_message_count"][0]["message_count"] = 100
    (bag / METADATA).write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}))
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
    assert report.reader == "salvage"  # rosbags refused the chunk; the rest was salvaged here


def test_a_complete_bag_is_read_through_rosbags_split_or_not(tmp_path):
    for bag in (_write(tmp_path / "one", range(0, 120), chunk_size=4096), _split_bag(tmp_path)):
        messages, report = read_messages(bag)
        assert report.reader == "rosbags" and report.finalised and not report.warnings, bag
        assert _steps(messages) == list(range(len(messages))) and report.messages == report.expected


def _summary_start(path) -> int:
    data = path.read_bytes()
    return int.from_bytes(data[-8 - 29 + 9 : -8 - 29 + 17], "little")  # the footer's summary_start field


def test_the_summary_crc_is_checked_before_rosbags_is_trusted_with_a_file(tmp_path):
    """rosbags reads the chunk index and counts from an MCAP summary without its CRC; the reader checks that CRC
    first (the MCAP spec's: the summary section and the footer's fields before it), so a file whose summary is
    damaged is salvaged here, which still finds every message."""
    from a1_bag.bagfile import _summary_intact

    bag = _write(tmp_path / "bag", range(0, 300), chunk_size=4096)
    file = bag / "bag_0.mcap"
    intact = file.read_bytes()
    assert _summary_intact(file)
    for where in (_summary_start(file) + 20, len(intact) - 8 - 29 + 12):  # in the summary; in the footer's fields
        data = bytearray(intact)
        data[where] ^= 0x01
        file.write_bytes(bytes(data))
        assert not _summary_intact(file), where
        messages, report = read_messages(bag)
        assert report.reader == "salvage" and _steps(messages) == list(range(300))
    file.write_bytes(intact[:-1])  # no whole footer
    assert not _summary_intact(file)


def test_an_unfinished_bag_is_salvaged_not_read_by_rosbags(tmp_path):
    bag = _write(tmp_path / "bag", range(0, 300), chunk_size=4096)
    file = bag / "bag_0.mcap"
    file.write_bytes(file.read_bytes()[: file.stat().st_size // 2])  # the writer died half-way
    messages, report = read_messages(bag)
    assert report.reader == "salvage" and not report.finalised
    assert 0 < len(messages) < 300


def test_a_file_that_is_not_mcap_says_so(tmp_path):
    fake = tmp_path / "notes.mcap"
    fake.write_text("these are my notes, not a bag\n" * 10)
    with pytest.raises(BagError, match="not an MCAP file"):
        read_messages(fake)


def test_a_killed_writer_loses_at_most_one_flush_period_of_log_time(tmp_path):
    """In lockstep the sim runs faster than real time: flushing by wall time alone would lose seconds of
    sim time to a SIGKILL. Here 20 s of log time are written in well under a second of wall time; a copy
    of the file taken before close (what a SIGKILL leaves) still holds all but the last 0.5 s."""
    writer = BagWriter(tmp_path / "bag", flush_period=0.5)
    writer.add_topic(TOPIC, TARGETS)
    for step in range(2000):  # 10 ms of log time each
        writer.write(TOPIC, _targets(step, 0.0), log_time_ns=step * 10_000_000)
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


def test_a_bag_recorded_with_the_installed_definitions_is_not_taken_for_another(tmp_path):
    from a1_bag.bagfile import definition_changed

    messages, _ = read_messages(_write(tmp_path / "bag", range(3)))
    assert messages and messages[0].definition and not any(definition_changed(m) for m in messages)


@pytest.mark.parametrize("mode", ["FILE", "MESSAGE"])
def test_a_compressed_bag_recorded_elsewhere_is_read_whole(tmp_path, mode):
    """`ros2 bag record --compression-mode file|message --compression-format zstd` (here written by rosbags, an
    implementation of rosbag2's formats): a complete bag is read as rosbag2's readers read it. Before, the
    file-compressed one was refused as "not an MCAP file" and the message-compressed one as "not CDR-encoded"."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.writer import CompressionFormat, CompressionMode

    bag = tmp_path / "bag"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode[mode], CompressionFormat.ZSTD)
    with writer:
        connection = writer.add_connection(TOPIC, TARGETS, typestore=STORE)
        for step in range(30):
            writer.write(connection, step * 40_000_000, _targets(step, 0.01 * step))
    messages, report = read_messages(bag)
    assert _steps(messages) == list(range(30)) and not report.warnings and report.finalised
    assert messages[0].definition  # the stored definition comes with each message
    assert read_messages(bag, {"/not_recorded"})[0] == []  # (rosbags reads an empty selection as "all")


def test_a_compressed_bag_that_yields_fewer_messages_than_it_lists_is_refused(tmp_path):
    """rosbags trusts a file's summary without its CRC (a flipped byte there lost messages silently): what it
    reads is counted against the bag's own count, and a shortfall is one error line, never a short result."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.writer import CompressionFormat, CompressionMode

    bag = tmp_path / "bag"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.FILE, CompressionFormat.ZSTD)
    with writer:
        connection = writer.add_connection(TOPIC, TARGETS, typestore=STORE)
        for step in range(30):
            writer.write(connection, step * 40_000_000, _targets(step, 0.0))
    info = yaml.safe_load((bag / METADATA).read_text())
    info["rosbag2_bagfile_information"]["topics_with_message_count"][0]["message_count"] = 31
    (bag / METADATA).write_text(yaml.safe_dump(info))
    with pytest.raises(BagError, match="30 of 31"):
        read_messages(bag)
