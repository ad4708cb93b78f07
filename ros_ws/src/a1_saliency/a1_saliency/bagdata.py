"""An episode as the offline tools see it: policy steps and ground truth, loaded from a bag.

Inputs come from /a1/policy_step (the exact observations, with their layout); a bag without it
is rebuilt from the raw sensor topics with the estimator core, and the load says so.
"""

from __future__ import annotations

from bisect import bisect_left
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from a1_bag.bagfile import BagError, BagMessage, bag_topics, deserialize, read_messages
from a1_core import convention as cv
from a1_core.estimator import FeedbackEstimator
from a1_core.layouts import Layout, LayoutEntry
from a1_core.messages import (
    MessageError,
    parts_from_samples_message,
    raw_sensors_from_messages,
    raw_sensors_from_parts,
    stamp_ns,
)
from a1_core.policy_metadata import PolicyMetadata
from a1_core.rotations import quat_to_matrix
from a1_core.sensors import RawSensors
from a1_core.topics import SENSOR_TOPICS, TOPIC_TYPES, TOPICS, bag_namespace, in_namespace

from a1_saliency.metrics import Trajectory

STACK_KEYS = ("policy_step", "episode", *SENSOR_TOPICS)
RAW_KEYS = ("joint_states", "imu", "foot_contacts", "odom")


@dataclass(frozen=True)
class BagTopics:
    """The stack's topic names as one bag recorded them (under the namespace its graph ran in)."""

    namespace: str = "/"

    def __getitem__(self, key: str) -> str:
        return in_namespace(TOPICS[key], self.namespace)

    @property
    def expected_types(self) -> dict[str, str]:
        return {self[k]: TOPIC_TYPES[k] for k in STACK_KEYS}

    @property
    def raw(self) -> tuple[str, ...]:
        return tuple(self[k] for k in RAW_KEYS)


def bag_stack_topics(path: Path) -> BagTopics:
    names = bag_topics(path)  # its own BagErrors pass through unchanged
    try:
        return BagTopics(bag_namespace(names))
    except ValueError as err:
        raise BagError(f"{path}: {err}; record one robot per bag") from None


@dataclass
class Episode:
    path: Path
    entries: list[LayoutEntry]
    observations: np.ndarray  # [T, D]
    stamps_ns: np.ndarray  # [T]
    actions: np.ndarray | None = None  # [T, 12] as recorded
    source: str = "policy_step"  # or "rebuilt from raw topics"
    trajectory: Trajectory | None = None
    notes: list[str] = field(default_factory=list)
    first_step: int = 0  # the control step of the first recorded policy step (0: from the episode's start)
    index: int = 0  # the episode's place in its bag (a bag can hold several)
    episodes_in_bag: int = 1


def _by_stamp(messages: list[BagMessage]) -> dict[int, Any]:
    """Decoded messages keyed by header stamp; lockstep re-sends (same stamp) keep the first copy."""
    out: dict[int, object] = {}
    for m in messages:
        msg = deserialize(m)
        out.setdefault(stamp_ns(msg.header), msg)
    return out


def _check_types(messages: list[BagMessage], path: Path, names: BagTopics) -> dict[str, list[BagMessage]]:
    topics: dict[str, list[BagMessage]] = {}
    expected_types = names.expected_types
    for m in messages:
        expected = expected_types.get(m.topic)
        if expected and m.type != expected:
            raise BagError(
                f"{path}: topic {m.topic} holds {m.type}, expected {expected}; was it recorded from this stack?"
            )
        topics.setdefault(m.topic, []).append(m)
    return topics


def layout_entries(labels: list[str], sizes: list[int]) -> list[LayoutEntry]:
    entries, start = [], 0
    for label, size in zip(labels, sizes, strict=True):
        name, history = label, 0
        if label.endswith("]") and "[-" in label:
            name, history = label[: label.index("[-")], int(label[label.index("[-") + 2 : -1])
        entries.append(LayoutEntry(name, history, start, start + int(size)))
        start += int(size)
    return entries


def load_episode(path: str | Path, metadata: PolicyMetadata | None = None, warn=print) -> Episode:
    """Load a bag that holds one episode (a bag of several is an error that says so)."""
    episodes = load_episodes(path, metadata, warn)
    if len(episodes) > 1:
        raise BagError(
            f"{path}: holds {len(episodes)} episodes (the control step restarts); analyse them with "
            "a1-saliency, which takes each episode of a bag separately"
        )
    return episodes[0]


def load_episodes(path: str | Path, metadata: PolicyMetadata | None = None, warn=print) -> list[Episode]:
    """Every episode of one bag. `metadata` (the policy's) is needed to rebuild observations and to check
    layouts. A restart of the control step (a reset, two runs in one bag) begins a new episode; a step
    re-sent unchanged counts once; two different steps with one stamp are an error."""
    path = Path(path)
    names = bag_stack_topics(path)
    messages, report = read_messages(path, set(names.expected_types))
    for warning in report.warnings:
        warn(f"warning: {warning}")
    topics = _check_types(messages, path, names)
    if names["policy_step"] in topics:
        episodes = [
            _episode_from_steps(path, segment, metadata, index, warn)
            for index, segment in enumerate(_policy_step_segments(path, topics[names["policy_step"]]))
        ]
        for episode in episodes:
            episode.episodes_in_bag = len(episodes)
        if len(episodes) > 1:
            warn(f"note: {path} holds {len(episodes)} episodes (the control step restarts); each is analysed alone")
            _refuse_shared_stamps(path, episodes)
    else:
        missing = [t for t in names.raw if t not in topics]
        if missing and names["sensor_samples"] not in topics:
            raise BagError(
                f"{path}: no {names['policy_step']} and no raw topics {missing} to rebuild it from; "
                f"record {names['policy_step']} (a1-record records it by default)"
            )
        if metadata is None:
            raise BagError(f"{path}: no {names['policy_step']}; pass --policy so observations can be rebuilt")
        episodes = rebuild_from_raw(path, topics, metadata.layout, metadata, names, warn)
        for index, episode in enumerate(episodes):
            episode.index, episode.episodes_in_bag = index, len(episodes)
        warn(f"note: {path} has no /a1/policy_step: observations rebuilt from the raw topics with the estimator")
        if len(episodes) > 1:
            warn(f"note: {path} holds {len(episodes)} episodes (the simulator reset); each is analysed alone")
    for episode in episodes:
        if not np.all(np.isfinite(episode.observations)):
            bad = np.argwhere(~np.isfinite(episode.observations))[0]
            raise BagError(f"{path}: NaN or infinite input at step {bad[0]}, dimension {bad[1]}; the run was faulty")
        episode.trajectory = load_trajectory(topics, episode.stamps_ns, path, names)
    return episodes


def _policy_step_segments(path: Path, messages: list[BagMessage]) -> list[list]:
    """The policy steps in recording order, cut where the control step or the stamp goes back."""
    segments: list[list] = [[]]
    for message in messages:
        step = deserialize(message)
        if step.safe_hold:
            continue
        ns = stamp_ns(step.header)
        current = segments[-1]
        if current and (ns, step.step) == (stamp_ns(current[-1].header), current[-1].step):
            previous = current[-1]
            if list(previous.observation) != list(step.observation) or list(previous.action) != list(step.action):
                raise BagError(
                    f"{path}: two different policy steps {step.step} share the stamp {ns / 1e9:.3f} s "
                    "(two runs recorded into one bag?); record each run in its own bag"
                )
            continue  # the same step re-sent
        if current and (step.step <= current[-1].step or ns < stamp_ns(current[-1].header)):
            segments.append(current := [])
        current.append(step)
    if not segments[0]:
        raise BagError(f"{path}: /a1/policy_step holds no policy output (only safe-hold steps)")
    return segments


def _episode_from_steps(path: Path, steps: list, metadata: PolicyMetadata | None, index: int, warn) -> Episode:
    first = steps[0]
    entries = layout_entries(list(first.layout_names), list(first.layout_sizes))
    size = entries[-1].stop if entries else 0
    if metadata is not None:
        expected = [(e.label, e.stop - e.start) for e in metadata.layout.entries]
        found = [(e.label, e.stop - e.start) for e in entries]
        if expected != found:
            raise BagError(
                f"{path}: the bag's inputs {[f'{n}({k})' for n, k in found]} do not match the policy's layout "
                f"{[f'{n}({k})' for n, k in expected]}; analyse the bag with the policy that drove it"
            )
    for s in steps:
        if len(s.observation) != size or len(s.action) != 12:
            raise BagError(
                f"{path}: /a1/policy_step at control step {s.step} holds {len(s.observation)} observation values "
                f"and {len(s.action)} actions; its layout needs {size} and 12 (a corrupt or foreign recording)"
            )
    obs = np.array([s.observation for s in steps], dtype=np.float64)
    actions = np.array([s.action for s in steps], dtype=np.float64)
    stamps = np.array([stamp_ns(s.header) for s in steps])
    episode = Episode(path, entries, obs, stamps, actions)
    episode.first_step = int(first.step)
    episode.index = index
    if first.step > 0:
        note = (
            f"the policy steps of {path} begin at control step {first.step}, not 0: the recording missed the "
            "episode's start, and metrics that need the whole episode (the recovery time, a fall at the start) "
            "describe only the recorded part"
        )
        episode.notes.append(note)
        warn(f"note: {note}")
    return episode


def _refuse_shared_stamps(path: Path, episodes: list[Episode]) -> None:
    """Ground truth is matched by stamp: episodes whose stamps overlap cannot be told apart."""
    seen: set[int] = set()
    for episode in episodes:
        stamps = set(episode.stamps_ns.tolist())
        if stamps & seen:
            raise BagError(
                f"{path}: two episodes in the bag share stamps (two runs with one clock recorded together); "
                "record each run in its own bag"
            )
        seen |= stamps


def _raw_samples(path: Path, topics, names: BagTopics) -> tuple[dict[int, RawSensors], set[int]]:
    """Every complete sensor sample in the bag by stamp, and the episode starts the bag names: from
    /a1/sensor_samples (the simulator's batches, each naming its episode's first sample) when recorded, else
    from the four sensor topics where all four share a stamp; starts also from /a1/sim/episode_start."""
    starts = {stamp_ns(deserialize(m)) for m in topics.get(names["episode"], [])}  # (a Header: its stamp)
    batches = names["sensor_samples"]
    if batches in topics:
        out: dict[int, RawSensors] = {}
        latest_start = 0
        for message in topics[batches]:
            batch = deserialize(message)
            start = int(getattr(batch, "episode_start_ns", 0))  # (bags from before the field: one episode)
            if start < latest_start:
                raise BagError(
                    f"{path}: the sample batches go back from the episode started at {latest_start / 1e9:.3f} s to "
                    f"one started at {start / 1e9:.3f} s (two runs with one clock recorded together); record each "
                    "run in its own bag"
                )
            latest_start = start
            starts.add(start)
            for part in parts_from_samples_message(batch):
                raw = raw_sensors_from_parts(part)
                if out.setdefault(part.stamp_ns, raw) is not raw and not _same_sample(out[part.stamp_ns], raw):
                    raise BagError(
                        f"{path}: two different sensor samples share the stamp {part.stamp_ns / 1e9:.3f} s (two "
                        "runs with one clock recorded together); record each run in its own bag"
                    )
        return out, starts
    per_topic = {t: _by_stamp(topics[t]) for t in names.raw}
    common = sorted(set.intersection(*(set(v) for v in per_topic.values())))
    return {ns: raw_sensors_from_messages(*(per_topic[t][ns] for t in names.raw)) for ns in common}, starts


def _same_sample(a: RawSensors, b: RawSensors) -> bool:
    """Whether two samples with one stamp are one sample sent twice (a lockstep re-send), not two runs'."""
    return all(
        np.array_equal(getattr(a, name), getattr(b, name))
        for name in ("joint_position", "joint_velocity", "imu_orientation", "base_position", "foot_forces")
    )


def rebuild_from_raw(
    path: Path, topics, layout: Layout, metadata: PolicyMetadata, names: BagTopics | None = None, warn=print
) -> list[Episode]:
    """Observations as the estimator made them, one episode at a time: each episode's filters start from its
    first sample, every sample on the policy's filter grid passes them, and each control instant closes a
    step. A bag without the samples the filters need is an error."""
    try:
        samples, starts = _raw_samples(path, topics, names or BagTopics())
    except MessageError as err:
        raise BagError(f"{path}: {err}") from None
    if not samples:
        raise BagError(f"{path}: the raw topics share no stamp; cannot rebuild observations")
    stamps = sorted(samples)
    # an episode runs from its start to the next one; the samples before the first start inside the recording
    # (a recording that began mid-episode, or a source without episodes) are one more, on the grid of the
    # latest start before them when the bag names one
    bounds = sorted({stamps[0], *(ns for ns in starts if stamps[0] < ns <= stamps[-1])})
    edges = [bisect_left(stamps, ns) for ns in bounds] + [len(stamps)]
    episodes = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        segment = stamps[lo:hi]
        anchor = max((ns for ns in starts if ns <= segment[0]), default=segment[0])
        episode = _rebuild_episode(path, samples, segment, anchor, layout, metadata)
        if episode is None:
            warn(
                f"note: {path}: the samples from {segment[0] / 1e9:.3f} s hold fewer than two control steps of "
                "their episode; left out"
            )
            continue
        if episode.notes:
            warn(f"note: {episode.notes[-1]}")
        episodes.append(episode)
    if not episodes:
        raise BagError(f"{path}: no episode in the bag holds two control steps of sensor samples")
    return episodes


def _rebuild_episode(
    path: Path, samples: dict[int, RawSensors], stamps: list[int], anchor: int, layout: Layout, metadata: PolicyMetadata
) -> Episode | None:
    """One episode's observations from its samples, on the filter and control grids anchored at its start
    (`anchor`); None when it holds fewer than two control steps."""
    config = metadata.estimator
    filter_ns = int(round(1e9 / config.filter_rate_hz))
    control_ns = int(round(1e9 / config.control_rate_hz))
    steps = [ns for ns in stamps if (ns - anchor) % control_ns == 0]
    if len(steps) < 2:
        return None
    on_grid = [ns for ns in stamps if ns >= steps[0] and (ns - anchor) % filter_ns == 0]
    needed = (len(steps) - 1) * config.samples_per_control + 1
    if len(on_grid) < needed:
        raise BagError(
            f"{path}: the policy filters its inputs at {config.filter_rate_hz:g} Hz, but the bag holds "
            f"{len(on_grid)} sensor samples for {len(steps)} control steps ({needed} needed) in the episode from "
            f"{steps[0] / 1e9:.3f} s; record /a1/sensor_samples or the sensor topics at the sensor rate"
        )
    first_step = (steps[0] - anchor) // control_ns
    estimator = FeedbackEstimator(config, layout)
    obs = [estimator.reset(samples[steps[0]], step=first_step)]
    batch: list[RawSensors] = []
    for ns in on_grid[1:]:
        batch.append(samples[ns])
        if (ns - anchor) % control_ns == 0:
            obs.append(estimator.update(batch))
            batch = []
    episode = Episode(path, list(layout.entries), np.array(obs), np.array(steps), None, "rebuilt from raw topics")
    episode.first_step = first_step
    if first_step > 0:
        episode.notes.append(
            f"the sensor samples of {path} begin at control step {first_step} of their episode, not 0: the "
            "recording missed the episode's start, so the filters start from that step's sample (the first rebuilt "
            "inputs differ from the policy's until they settle) and whole-episode metrics describe only the "
            "recorded part"
        )
    return episode


def _canonical(joint_state, field: str, path: Path) -> np.ndarray:
    """A JointState's `field` (position, velocity, effort) in canonical order and signs (URDF names, or
    canonical ones in older bags)."""
    mapping = cv.joint_state_mapping(tuple(joint_state.name))
    if mapping is None:
        raise BagError(f"{path}: joint_states names {list(joint_state.name)} are not the A1 URDF's 12 joints")
    order, factor = mapping
    return factor * np.asarray(getattr(joint_state, field), dtype=np.float64)[order]


def load_trajectory(topics, stamps_ns: np.ndarray, path: Path, names: BagTopics | None = None) -> Trajectory | None:
    """Ground truth at the policy steps' stamps, from the sim's ground-truth topics (None without them)."""
    names = names or BagTopics()
    odom_topic, feet_topic, joints_topic = names["ground_truth_odom"], names["ground_truth_feet"], names["joint_states"]
    if odom_topic not in topics or feet_topic not in topics:
        return None
    odom = _by_stamp(topics[odom_topic])
    feet = _by_stamp(topics[feet_topic])
    joints = _by_stamp(topics[joints_topic]) if joints_topic in topics else {}
    rows = [ns for ns in stamps_ns if ns in odom and ns in feet]
    if len(rows) < 2:
        raise BagError(f"{path}: ground-truth topics do not cover the policy steps; record /a1/ground_truth/*")
    pos, orn, vel, foot, tau, touching, angles = [], [], [], [], [], [], []
    for i, ns in enumerate(rows):
        o = odom[ns]
        q = np.array(
            [o.pose.pose.orientation.x, o.pose.pose.orientation.y, o.pose.pose.orientation.z, o.pose.pose.orientation.w]
        )
        pos.append([o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z])
        orn.append(q)
        v = o.twist.twist.linear
        vel.append(quat_to_matrix(q) @ np.array([v.x, v.y, v.z]))  # REP 105: twist in the base frame
        foot.append([[p.x, p.y, p.z] for p in feet[ns].position])
        touching.append(bool(feet[ns].body_ground_contact))
        if i > 0 and ns in joints:  # the torques of each control step (the reset sample has none), as rollouts record
            tau.append(_canonical(joints[ns], "effort", path))
        if ns in joints:
            angles.append(_canonical(joints[ns], "position", path))
    dt = float(np.median(np.diff(rows))) / 1e9
    try:
        return Trajectory(
            np.array(pos),
            np.array(orn),
            np.array(vel),
            np.array(foot),
            np.array(tau) if tau else np.zeros((1, 12)),
            dt,
            np.array(touching),
            np.array(angles) if len(angles) == len(rows) else None,  # only with every row's joint state
        )
    except ValueError as err:
        raise BagError(f"{path}: {err}") from None
