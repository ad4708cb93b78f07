"""An episode as the offline tools see it: policy steps and ground truth, loaded from a bag.

Inputs come from /a1/policy_step (the exact observations, with their layout); a bag without it
is rebuilt from the raw sensor topics with the estimator core, and the load says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from a1_policy.checkpoint import PolicyMetadata
from a1_policy.estimator import FeedbackEstimator
from a1_policy.layouts import Layout, LayoutEntry
from a1_policy.messages import MessageError, raw_sensors_from_messages, stamp_ns
from a1_sim.rotations import quat_to_matrix
from a1_sim.topics import SENSOR_TOPICS, TOPIC_TYPES, TOPICS

from a1_saliency.bagfile import BagError, BagMessage, deserialize, read_messages
from a1_saliency.metrics import Trajectory

EXPECTED_TYPES = {TOPICS[k]: TOPIC_TYPES[k] for k in ("policy_step", *SENSOR_TOPICS)}
RAW_TOPICS = tuple(TOPICS[k] for k in ("joint_states", "imu", "foot_contacts", "odom"))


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


def _by_stamp(messages: list[BagMessage]) -> dict[int, object]:
    """Decoded messages keyed by header stamp; lockstep re-sends (same stamp) keep the first copy."""
    out: dict[int, object] = {}
    for m in messages:
        msg = deserialize(m)
        out.setdefault(stamp_ns(msg.header), msg)
    return out


def _check_types(messages: list[BagMessage], path: Path) -> dict[str, list[BagMessage]]:
    topics: dict[str, list[BagMessage]] = {}
    for m in messages:
        expected = EXPECTED_TYPES.get(m.topic)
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
    """Load one bag. `metadata` (the policy's) is needed to rebuild observations and to check layouts."""
    path = Path(path)
    messages, report = read_messages(path, set(EXPECTED_TYPES))
    for warning in report.warnings:
        warn(f"warning: {warning}")
    topics = _check_types(messages, path)
    if "/a1/policy_step" in topics:
        steps = list(_by_stamp(topics["/a1/policy_step"]).items())
        steps.sort(key=lambda kv: kv[0])
        steps = [(ns, s) for ns, s in steps if not s.safe_hold]
        if not steps:
            raise BagError(f"{path}: /a1/policy_step holds no policy output (only safe-hold steps)")
        first = steps[0][1]
        entries = layout_entries(list(first.layout_names), list(first.layout_sizes))
        obs = np.array([s.observation for _, s in steps], dtype=np.float64)
        actions = np.array([s.action for _, s in steps], dtype=np.float64)
        episode = Episode(path, entries, obs, np.array([ns for ns, _ in steps]), actions)
        if metadata is not None:
            expected = [(e.label, e.stop - e.start) for e in metadata.layout.entries]
            found = [(e.label, e.stop - e.start) for e in entries]
            if expected != found:
                raise BagError(
                    f"{path}: the bag's inputs {[f'{n}({k})' for n, k in found]} do not match the policy's layout "
                    f"{[f'{n}({k})' for n, k in expected]}; analyse the bag with the policy that drove it"
                )
    else:
        missing = [t for t in RAW_TOPICS if t not in topics]
        if missing:
            raise BagError(
                f"{path}: no /a1/policy_step and no raw topics {missing} to rebuild it from; "
                "record /a1/policy_step (a1-record records it by default)"
            )
        if metadata is None:
            raise BagError(f"{path}: no /a1/policy_step; pass --policy so observations can be rebuilt")
        episode = rebuild_from_raw(path, topics, metadata.layout, metadata)
        warn(f"note: {path} has no /a1/policy_step: observations rebuilt from the raw topics with the estimator")
    if not np.all(np.isfinite(episode.observations)):
        bad = np.argwhere(~np.isfinite(episode.observations))[0]
        raise BagError(f"{path}: NaN or infinite input at step {bad[0]}, dimension {bad[1]}; the run was faulty")
    episode.trajectory = load_trajectory(topics, episode.stamps_ns, path)
    return episode


def rebuild_from_raw(path: Path, topics, layout: Layout, metadata: PolicyMetadata) -> Episode:
    per_topic = {t: _by_stamp(topics[t]) for t in RAW_TOPICS}
    common = sorted(set.intersection(*(set(v) for v in per_topic.values())))
    if not common:
        raise BagError(f"{path}: the raw topics share no stamp; cannot rebuild observations")
    period = int(round(1e9 / metadata.estimator.rate_hz))
    t0 = common[0]
    due = [ns for ns in common if (ns - t0) % period == 0]
    estimator = FeedbackEstimator(metadata.estimator, layout)
    obs = []
    try:
        for i, ns in enumerate(due):
            raw = raw_sensors_from_messages(*(per_topic[t][ns] for t in RAW_TOPICS))
            obs.append(estimator.reset(raw) if i == 0 else estimator.update(raw))
    except MessageError as err:
        raise BagError(f"{path}: {err}") from None
    return Episode(path, list(layout.entries), np.array(obs), np.array(due), None, "rebuilt from raw topics")


def load_trajectory(topics, stamps_ns: np.ndarray, path: Path) -> Trajectory | None:
    """Ground truth at the policy steps' stamps, from the sim's ground-truth topics (None without them)."""
    if "/a1/ground_truth/odom" not in topics or "/a1/ground_truth/feet" not in topics:
        return None
    odom = _by_stamp(topics["/a1/ground_truth/odom"])
    feet = _by_stamp(topics["/a1/ground_truth/feet"])
    joints = _by_stamp(topics["/a1/joint_states"]) if "/a1/joint_states" in topics else {}
    rows = [ns for ns in stamps_ns if ns in odom and ns in feet]
    if len(rows) < 2:
        raise BagError(f"{path}: ground-truth topics do not cover the policy steps; record /a1/ground_truth/*")
    pos, orn, vel, foot, tau, touching = [], [], [], [], [], []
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
            tau.append(np.asarray(joints[ns].effort, dtype=np.float64))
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
        )
    except ValueError as err:
        raise BagError(f"{path}: {err}") from None
