"""A recorder whose disk refuses a write stops with one error line and a non-zero exit, and the bag keeps
every message flushed before the refusal.

The disk filling up is made real with a file size limit on the recorder's process (RLIMIT_FSIZE): past it
the kernel refuses each write with EFBIG, as a full disk refuses it with ENOSPC (Python ignores SIGXFSZ, so
the refusal arrives as an OSError, the same path)."""

from __future__ import annotations

import resource
import subprocess

import pytest
from a1_bag import bagfile
from a1_bag.bagfile import BagWriter, read_messages
from a1_msgs.msg import JointTargets
from a1_ros.testing import Procs, node_cmd, recorder_cmd, ros_env, wait_for
from rclpy.serialization import serialize_message

LIMIT_BYTES = 256 * 1024


def _limited(limit: int):
    return lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))


@pytest.mark.slow  # starts DDS processes
def test_the_recorder_stops_with_one_line_and_keeps_the_flushed_messages(tmp_path):
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    bag = tmp_path / "bag"
    try:
        log = open(tmp_path / "logs" / "recorder.log", "w")  # noqa: SIM115
        recorder = subprocess.Popen(
            recorder_cmd(bag, None, "flush_period:=0.1"),
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=_limited(LIMIT_BYTES),
        )
        procs.items.append(("recorder", recorder))
        procs.start(
            "sim",
            node_cmd("a1_sim.sim_node", "-p", "mode:=realtime", "-p", "wait_for_subscribers:=1"),
        )
        assert wait_for(lambda: recorder.poll() is not None, 120), procs.log("recorder")
    finally:
        procs.stop_all()
    text = procs.log("recorder")
    assert recorder.returncode == 1, text
    assert "Traceback" not in text, text
    errors = [line for line in text.splitlines() if "cannot write the bag" in line]
    assert len(errors) == 1 and "File too large" in errors[0] and "free disk space" in errors[0], text
    messages, report = read_messages(bag)
    assert not report.finalised
    assert len(messages) > 100  # at 500 Hz the samples fill 256 KiB in well under a minute


def _refusing_writer(tmp_path, monkeypatch) -> tuple[BagWriter, list]:
    """A writer whose next flush the disk refuses; returns it and the list of refused write attempts."""
    writer = BagWriter(tmp_path / "bag", flush_period=1e9)
    writer.add_topic("/t", "a1_msgs/msg/JointTargets")
    data = serialize_message(JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=0))
    for step in range(10):
        writer.write("/t", data, log_time_ns=step)
    writer.flush()
    attempts: list = []

    def full(*_args):
        attempts.append(1)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(writer._stream, "write", full)
    return writer, attempts


def test_after_a_refused_write_the_writer_writes_nothing_more(tmp_path, monkeypatch):
    writer, attempts = _refusing_writer(tmp_path, monkeypatch)
    data = serialize_message(JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=1))
    file = tmp_path / "bag" / writer.file_name
    size = file.stat().st_size
    raised = 0
    for step in range(10, 5000):  # enough to fill the open chunk and flush
        try:
            writer.write("/t", data, log_time_ns=step)
            if step % 1000 == 0:
                writer.flush()
        except bagfile.BagWriteError as err:
            raised += 1
            assert "No space left on device" in str(err) and "10 messages flushed" in str(err)
    assert len(attempts) == 1 and raised > 1  # the disk was asked once; every later write refused at once
    monkeypatch.undo()  # the disk has room again: still nothing is written over the flushed part
    writer.close()
    assert file.stat().st_size == size
    messages, report = read_messages(tmp_path / "bag")
    assert len(messages) == 10 and not report.finalised


def test_the_refusal_counts_the_files_a_split_finished(tmp_path, monkeypatch):
    writer = BagWriter(tmp_path / "bag", flush_period=1e9, max_bag_duration=1.0)
    writer.add_topic("/t", "a1_msgs/msg/JointTargets")
    data = serialize_message(JointTargets(joint_names=["j"] * 12, position=[0.0] * 12, step=0))
    for step in range(30):  # 0.1 s apart: the split after 1 s closes the first file whole
        writer.write("/t", data, log_time_ns=step * 100_000_000)

    def full(*_args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(writer._stream, "write", full)
    with pytest.raises(bagfile.BagWriteError, match="keeps the 20 messages flushed"):
        writer.flush()
