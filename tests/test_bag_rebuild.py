"""Observations rebuilt from a bag's sample batches when it has no /a1/policy_step: one episode at a time, each on
the grid of its own start, a recording that missed an episode's start said so and its phase kept, a remnant too
short for a control step left out with a note, and two runs with one clock refused. Real bags on disk (no ROS)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from a1_bag.bagfile import BagError, BagWriter, read_messages
from a1_core import convention as cv
from a1_core.checkpoint import load_policy
from a1_core.sensor_samples import SAMPLE_FIELDS
from a1_core.states import phase_vector
from a1_core.typestore import typestore
from a1_saliency.bagdata import load_episodes

ROOT = Path(__file__).resolve().parents[1]
MS = 1_000_000
TOPIC, TYPE = "/a1/sensor_samples", "a1_msgs/msg/SensorSamples"


def _batch(stamps: list[int], episode_start: int, speed: float = 1.0) -> bytes:
    """One a1_msgs/SensorSamples of standing samples, the base drifting forward at `speed` m/s."""
    store = typestore()
    n = len(stamps)
    values = {name: np.zeros(n * width) for name, width in SAMPLE_FIELDS}
    values["joint_position"] = np.tile(cv.leg_pose(*((0.0, 0.8, -1.6),) * 4), n)
    values["imu_orientation"] = values["odom_orientation"] = np.tile([0.0, 0.0, 0.0, 1.0], n)
    values["imu_linear_acceleration"] = np.tile([0.0, 0.0, 9.81], n)
    values["odom_position"] = np.concatenate([[speed * ns / 1e9, 0.0, 0.3] for ns in stamps])
    header = store.types["std_msgs/msg/Header"](
        stamp=store.types["builtin_interfaces/msg/Time"](sec=0, nanosec=stamps[-1]), frame_id="base"
    )
    msg = store.types[TYPE](
        header=header, episode_start_ns=episode_start, stamp_ns=np.array(stamps, dtype=np.int64), **values
    )
    return bytes(store.serialize_cdr(msg, TYPE))


def _bag(folder: Path, batches: list[tuple[list[int], int]], speed: float = 1.0) -> Path:
    """The batches logged at their stamps, as a recorder on the simulation clock logs them."""
    writer = BagWriter(folder)
    writer.add_topic(TOPIC, TYPE)
    for stamps, start in batches:
        writer.write(TOPIC, _batch(stamps, start, speed), log_time_ns=stamps[-1])
    writer.close()
    return folder


def _period(last_ms: int) -> list[int]:
    """A lockstep control period's 20 samples, ending at the control instant `last_ms`."""
    return [(last_ms - 38 + 2 * i) * MS for i in range(20)]


def test_each_episode_is_rebuilt_on_its_own_grid_and_a_late_start_is_said(tmp_path):
    _, metadata = load_policy(ROOT / "policies/scratch/trot_full_sigma05")
    a, b, c = 0, 202 * MS, 324 * MS  # starts: each one sample period after the cut episode's last sample
    batches = [(_period(t), a) for t in (120, 160, 200)]  # the recorder joined episode A after its step 2
    batches += [([b], b)] + [(_period(t), b) for t in (242, 282, 322)]  # episode B, whole
    batches += [([c], c)]  # episode C: its first sample, then the recording ends
    notes: list[str] = []
    episodes = load_episodes(_bag(tmp_path / "bag", batches), metadata, notes.append)
    assert [e.stamps_ns.tolist() for e in episodes] == [
        [120 * MS, 160 * MS, 200 * MS],
        [b, 242 * MS, 282 * MS, 322 * MS],
    ]
    assert [e.first_step for e in episodes] == [3, 0] and [e.index for e in episodes] == [0, 1]
    assert "begin at control step 3" in episodes[0].notes[0] and not episodes[1].notes
    assert any("from 0.324 s hold fewer than two control steps" in n for n in notes)
    phase = next(e for e in metadata.layout.entries if e.name == "phase")
    rate, period = metadata.estimator.control_rate_hz, metadata.estimator.gait_period
    for episode in episodes:  # the phase clock counts from each episode's own start
        for row, step in zip(episode.observations, range(episode.first_step, 99), strict=False):
            np.testing.assert_allclose(row[phase.start : phase.stop], phase_vector(step, period, rate))


def test_two_runs_with_one_clock_in_one_bag_are_refused(tmp_path):
    """Two runs recorded into one bag on the simulation clock: their batches interleave by log time and share
    stamps with other values; merging them would rebuild one episode from two robots' samples."""
    _, metadata = load_policy(ROOT / "policies/scratch/trot_full_sigma05")
    run = [([0], 0), (_period(40), 0), (_period(80), 0)]
    first, second = _bag(tmp_path / "first", run), _bag(tmp_path / "second", run, speed=2.0)
    both = BagWriter(tmp_path / "both")
    both.add_topic(TOPIC, TYPE)
    for m in sorted(read_messages(first)[0] + read_messages(second)[0], key=lambda m: m.log_time_ns):
        both.write(TOPIC, m.data, m.log_time_ns)
    both.close()
    with pytest.raises(BagError, match="two runs"):
        load_episodes(tmp_path / "both", metadata, lambda _: None)
    assert len(load_episodes(first, metadata, lambda _: None)) == 1  # either run alone is one episode
