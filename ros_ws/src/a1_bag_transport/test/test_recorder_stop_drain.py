"""A stop that reaches every node at once (`ros2 launch`) must not cut a node that publishes after its own stop
(the live saliency node works off its queue) out of the bag: with `stop_drain` the recorder records on until
no other node publishes a recorded topic. Real processes, a real bag."""

from __future__ import annotations

import re
import signal
import sys
import time
from pathlib import Path

import pytest
from a1_bag.bagfile import read_messages
from a1_ros.testing import Procs, recorder_cmd, ros_env, wait_for

pytestmark = pytest.mark.slow

PUBLISHER = Path(__file__).with_name("draining_publisher.py")
AFTER_STOP_S = 1.5  # how long the publisher goes on after its stop signal


def _stop_both_at_once(tmp_path: Path, stop_drain: float) -> tuple[int, int, str]:
    """(messages published, messages in the bag, the recorder's log) after SIGINT to both at the same moment."""
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    bag = tmp_path / "bag"
    try:
        recorder = procs.start("recorder", recorder_cmd(bag, ["/a1/joint_targets"], f"stop_drain:={stop_drain}"))
        publisher = procs.start("publisher", [sys.executable, str(PUBLISHER), str(AFTER_STOP_S)])
        assert wait_for(lambda: "matched" in procs.log("publisher"), 60), procs.log("publisher")
        time.sleep(1.0)  # messages flow for a second before the stop
        recorder.send_signal(signal.SIGINT)
        publisher.send_signal(signal.SIGINT)
        assert publisher.wait(timeout=60) == 0, procs.log("publisher")
        assert recorder.wait(timeout=60) == 0, procs.log("recorder")
    finally:
        procs.stop_all()
    found = re.search(r"published (\d+) acked (True|False)", procs.log("publisher"))
    assert found, procs.log("publisher")
    messages, _ = read_messages(bag)
    return int(found.group(1)), len(messages), procs.log("recorder")


def test_with_stop_drain_the_bag_has_what_a_node_stopped_with_the_recorder_published_after_the_stop(tmp_path):
    published, recorded, log = _stop_both_at_once(tmp_path, stop_drain=5.0)
    assert recorded == published, f"{recorded} of {published} in the bag\n{log}"
    assert "until no other node published" in log, log


def test_without_stop_drain_the_recorder_finishes_at_once_as_ros2_bag_record(tmp_path):
    published, recorded, log = _stop_both_at_once(tmp_path, stop_drain=0.0)
    assert recorded < published, f"{recorded} of {published} in the bag\n{log}"  # 1.5 s of messages came too late
