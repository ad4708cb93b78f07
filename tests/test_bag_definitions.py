"""A bag recorded with an older definition of a message type than the one installed: the reader decodes it by the
definition the bag stored (a1_bag), and the player refuses to replay it (a1_bag_transport), since every
subscriber would misread its bytes."""

from __future__ import annotations

import numpy as np
import pytest
from a1_bag.bagfile import BagWriter, deserialize, read_messages
from a1_core.typestore import a1_msgs_dir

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
