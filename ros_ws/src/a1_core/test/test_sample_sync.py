"""The estimator node's sample synchronisation without ROS: which samples reach the filters, when a control step
completes, odometry held from a slower source, re-sent samples, episode starts and the sample grid."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.messages import SensorParts, assemble_parts
from a1_core.sample_sync import SampleSync

MS = 1_000_000  # ns


class SpyEstimator:
    """Records what the filters are given: resets (episode starts), each control period's samples (those filtered
    ahead of its control instant and those at it), and how many samples the control instant itself filtered."""

    def __init__(self) -> None:
        self.config = SimpleNamespace(control_rate_hz=25.0, filter_rate_hz=500.0, samples_per_control=20)
        self.resets: list[float] = []
        self.updates: list[list[float]] = []
        self.at_instant: list[int] = []
        self._ahead: list[float] = []

    def reset(self, raw) -> None:
        self.resets.append(raw.stamp)
        self._ahead = []

    def prefilter(self, samples) -> None:
        self._ahead += [r.stamp for r in samples]

    def update(self, samples) -> None:
        self.updates.append(self._ahead + [r.stamp for r in samples])
        self.at_instant.append(len(samples))
        self._ahead = []


def fields(stamp: int, odom_x: float = 0.0) -> dict[str, tuple]:
    joints = cv.leg_pose(*((0.0, -0.8, 1.6),) * 4)
    return {
        "joint_states": (stamp, tuple(cv.JOINT_STATE_NAMES), joints.copy(), np.zeros(12), np.zeros(12)),
        "imu": (stamp, np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3), np.array([0.0, 0.0, 9.81])),
        "foot_contacts": (stamp, np.zeros((4, 3))),
        "odom": (stamp, np.array([odom_x, 0.0, 0.3]), np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3)),
    }


def make_sync(**changes):
    spy = SpyEstimator()
    events: list[tuple[str, int | None]] = []
    options = {
        "tolerance_ns": 500_000,
        "odom_hold_ns": 100 * MS,
        "log_warning": lambda text: events.append(("warning", None)),
    } | changes
    sync = SampleSync(
        spy,  # type: ignore[arg-type]
        decode=lambda key, payload: payload,  # the payload is already the fields
        on_step=lambda stamp: events.append(("step", stamp)),
        on_resend=lambda: events.append(("resend", None)),
        log_error=lambda text: events.append(("error", None)),
        **options,
    )
    return sync, spy, events


def warned(events) -> int:
    return sum(kind == "warning" for kind, _ in events)


def feed(sync: SampleSync, stamp: int, order=("odom", "imu", "foot_contacts", "joint_states"), skip=()) -> None:
    f = fields(stamp)
    for key in order:
        if key not in skip:
            sync.message(key, stamp, f[key])


def steps(events) -> list[int | None]:
    return [stamp for kind, stamp in events if kind == "step"]


def test_a_control_period_s_samples_reach_the_filters_in_order_whatever_the_topic_order():
    sync, spy, events = make_sync()
    orders = [("odom", "imu", "foot_contacts", "joint_states"), ("joint_states", "foot_contacts", "imu", "odom")]
    for i in range(0, 41):  # 0 to 80 ms
        feed(sync, 2 * i * MS, order=orders[i % 2])
    assert spy.resets == [0.0]
    periods = [[pytest.approx(2e-3 * i) for i in range(1, 21)], [pytest.approx(2e-3 * i) for i in range(21, 41)]]
    assert spy.updates == periods  # 2, 4, ..., 40 ms, then 42, ..., 80 ms
    assert steps(events) == [0, 40 * MS, 80 * MS]
    for i in range(41, 61):  # up to 120 ms
        feed(sync, 2 * i * MS)
    assert steps(events) == [0, 40 * MS, 80 * MS, 120 * MS]


def test_batched_samples_take_the_same_path_as_samples_from_topics():
    per_topic, spy_a, events_a = make_sync()
    for i in range(0, 41):
        feed(per_topic, 2 * i * MS)
    batched, spy_b, events_b = make_sync()
    parts: list[SensorParts] = [assemble_parts(*fields(2 * i * MS).values()) for i in range(0, 41)]
    batched.samples(parts[:1])
    batched.samples(parts[1:21])
    batched.samples(parts[21:])
    assert (spy_b.resets, spy_b.updates, events_b) == (spy_a.resets, spy_a.updates, events_a)
    feed(batched, 82 * MS)  # once batches come, the per-topic copies are ignored
    assert events_b == events_a


def test_samples_that_come_one_by_one_are_filtered_before_the_control_instant():
    """Realtime: the period's samples reach the filters before its control instant, so the instant, which the
    policy waits for, filters one sample rather than twenty; a lockstep batch still goes through in one call."""
    per_topic, spy_a, events_a = make_sync()
    one_by_one, spy_b, events_b = make_sync()
    whole, spy_c, events_c = make_sync()
    parts: list[SensorParts] = [assemble_parts(*fields(2 * i * MS).values()) for i in range(0, 41)]
    for i, part in enumerate(parts):
        feed(per_topic, 2 * i * MS)
        one_by_one.samples([part])
    whole.samples(parts[:1])
    whole.samples(parts[1:21])
    whole.samples(parts[21:])
    assert spy_a.updates == spy_b.updates == spy_c.updates
    assert events_a == events_b == events_c
    assert spy_a.at_instant == spy_b.at_instant == [1, 1]
    assert spy_c.at_instant == [20, 20]


def test_a_lost_sample_shifts_neither_the_filter_grid_nor_the_control_instants():
    sync, spy, events = make_sync()
    for i in range(0, 61):
        if i in (20, 21):  # 40 and 42 ms lost: the control instant is the next sample, at 44 ms
            continue
        feed(sync, 2 * i * MS)
    assert steps(events) == [0, 44 * MS, 80 * MS, 120 * MS]  # the grid stays anchored at 0
    assert len(spy.updates[1]) == 18  # 46 ... 80 ms


def test_odometry_from_a_slower_source_is_held_up_to_its_age_limit():
    sync, spy, events = make_sync()
    feed(sync, 0)  # the episode's first sample, odometry and all
    # 2 ms: no odometry of its own; the next driver cycle (4 ms) moves on, so the 0 ms one stands in
    feed(sync, 2 * MS, skip=("odom",))
    feed(sync, 4 * MS, skip=("odom",))
    assert sync._last_taken_ns == 2 * MS  # taken with the held odometry
    stale, stale_spy, _ = make_sync(odom_hold_ns=1 * MS)
    feed(stale, 0)
    feed(stale, 2 * MS, skip=("odom",))
    feed(stale, 4 * MS, skip=("odom",))
    assert stale._last_taken_ns == 0  # 2 ms old odometry is past a 1 ms limit: the sample is not used


def test_a_re_sent_sample_asks_for_the_last_answer_again():
    sync, _, events = make_sync()
    for i in range(0, 21):
        feed(sync, 2 * i * MS)
    sync.message("joint_states", 40 * MS, fields(40 * MS)["joint_states"])
    assert events[-1] == ("resend", None)
    batched, _, batch_events = make_sync()
    parts = [assemble_parts(*fields(2 * i * MS).values()) for i in range(0, 21)]
    batched.samples(parts)
    batched.samples(parts[1:])  # the same batch again: its last stamp was answered
    assert batch_events == [("step", 0), ("step", 40 * MS), ("resend", None)]
    assert not warned(events) and batched.samples_missed == 0  # a re-send is not a short step


def test_a_new_episode_starts_the_filters_again_from_its_first_sample():
    sync, spy, events = make_sync()
    for i in range(0, 21):
        feed(sync, 2 * i * MS)
    sync.episode(1000 * MS)
    feed(sync, 998 * MS)  # before the new episode's start: ignored
    feed(sync, 1000 * MS)
    assert spy.resets == [0.0, 1.0] and steps(events)[-1] == 1000 * MS
    # the first sample arrived before the notice and was taken as a continuation: it is redone as a start
    late, late_spy, late_events = make_sync()
    feed(late, 0)
    feed(late, 2 * MS)
    late.episode(2 * MS)
    assert late_spy.resets == [0.0, pytest.approx(0.002)] and steps(late_events) == [0, 2 * MS]
    assert not warned(events) and not warned(late_events)


def test_a_cut_episode_s_step_closed_short_by_the_next_episode_s_first_sample_is_not_counted():
    """Per-topic samples: the new episode's first sample lands on the cut episode's control instant before its
    notice, closes that step short, and is then redone as the start: the short step never was one."""
    sync, spy, events = make_sync()
    for i in range(0, 11):  # 0 to 20 ms of the cut episode
        feed(sync, 2 * i * MS)
    feed(sync, 40 * MS)  # the new episode's first sample, taken as the cut episode's step at 40 ms
    assert sync.samples_missed == 9
    sync.episode(40 * MS)
    assert sync.samples_missed == 0 and spy.resets == [0.0, pytest.approx(0.04)]


def test_a_batch_of_a_new_episode_that_overtakes_its_notice_still_starts_the_episode():
    """The simulator's batches name their episode's start: the first batch of an episode that comes before the
    episode notice (another topic) starts it, instead of closing the next control step of the episode it cut
    short. Here the simulator samples at the control rate and resets at the 40 ms instant, so the new episode's
    first sample (one sample period later) falls on the cut episode's next control instant."""
    sync, spy, events = make_sync()
    parts: list[SensorParts] = [assemble_parts(*fields(2 * i * MS).values()) for i in range(0, 21)]
    sync.samples(parts[:1], 0)
    sync.samples(parts[1:], 0)  # the first control period, to the 40 ms instant
    start = 80 * MS
    sync.samples([assemble_parts(*fields(start, odom_x=1.0).values())], start)
    sync.episode(start)  # the notice, late: nothing more happens
    assert spy.resets == [0.0, pytest.approx(start / 1e9)]
    assert steps(events) == [0, 40 * MS, start]  # step 0 of the new episode, once; no step 2 of the old one
    assert len(spy.updates) == 1


def test_a_late_batch_of_the_cut_episode_never_moves_the_episode_back():
    """Notice B taken first, then a backlog batch of episode A (naming A's start), then B's first batch: one
    reset, at B; the old batch's samples are dropped, and no step 0 is published at an old stamp."""
    sync, spy, events = make_sync()
    parts: list[SensorParts] = [assemble_parts(*fields(2 * i * MS).values()) for i in range(0, 41)]
    sync.samples(parts[:1], 0)
    sync.samples(parts[1:21], 0)
    new = 82 * MS
    sync.episode(new)
    sync.samples(parts[21:], 0)  # the cut episode's last period, late
    sync.samples([assemble_parts(*fields(new, odom_x=1.0).values())], new)
    assert spy.resets == [0.0, pytest.approx(new / 1e9)]
    assert steps(events) == [0, 40 * MS, new]


def test_a_control_step_filtered_from_fewer_samples_than_its_period_holds_is_reported():
    """A sensor stream slower than the policy's filter rate (a simulator at publish_rate_hz 25 for a 500 Hz
    policy) leaves the filters 1 sample of 20 per step: the states then lag as the policy never saw in training,
    so each such step is counted and reported, never passed silently."""
    warnings: list[str] = []
    sync, spy, events = make_sync(log_warning=warnings.append)
    for i in range(0, 4):
        feed(sync, 40 * i * MS)  # one sample per control period
    assert steps(events) == [0, 40 * MS, 80 * MS, 120 * MS]
    assert sync.samples_missed == 3 * 19 and len(warnings) == 3
    assert "1 of 20" in warnings[0] and "500 Hz" in warnings[0]
    clean: list[str] = []
    sync, spy, events = make_sync(log_warning=clean.append)
    for i in range(0, 61):
        feed(sync, 2 * i * MS)
    assert sync.samples_missed == 0 and not clean
