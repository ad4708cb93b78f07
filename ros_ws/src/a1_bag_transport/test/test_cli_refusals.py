"""a1-play and a1-record refuse what they cannot do before any work starts: one error line naming the problem,
exit code 2, no traceback."""

from __future__ import annotations

import pytest
from a1_bag.bagfile import BagWriter
from a1_msgs.msg import JointTargets
from rclpy.serialization import serialize_message


def _write(folder, steps: range):
    writer = BagWriter(folder)
    writer.add_topic("/a1/joint_targets", "a1_msgs/msg/JointTargets")
    for step in steps:
        msg = JointTargets(joint_names=["j"] * 12, position=[0.01 * step] * 12, step=step)
        writer.write("/a1/joint_targets", serialize_message(msg), log_time_ns=step * 40_000_000)
    writer.close()
    return folder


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
