"""The stack's hot-path messages as bytes: what the sim, estimator and policy nodes send and read every
control step, through the generic codec (a1_ros.cdr_codec) with the frame ids, names and sizes fixed.

Each encoder's bytes decode to exactly the message the builders in a1_ros.ros_io make, and each decoder
returns what a1_core.messages takes from such a message (both tested); the builders stay as the oracle.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from a1_core import convention as cv
from a1_core import messages
from a1_core.sensor_samples import SAMPLE_FIELDS
from a1_core.sensors import GroundTruth, RawSensors

from a1_ros.cdr_codec import CdrError, Decoder, Encoder
from a1_ros.ros_io import NS, base_twist

STAMP = "header.stamp"


def stamp_fields(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of a stamp in ns."""
    return int(ns // NS), int(ns % NS)


def _stamp_ns(stamp: tuple[int, int]) -> int:
    return stamp[0] * NS + stamp[1]


def _floats(values) -> list[float]:
    return np.asarray(values, dtype=np.float64).ravel().tolist()


class SensorEncoders:
    """/clock, joint_states, imu and foot_contacts for one sample, and the ground-truth odometry."""

    def __init__(self, base_frame: str, world_frame: str) -> None:
        self._world_frame = world_frame
        self._feet: dict[tuple[str, ...], Encoder] = {}  # ground-truth feet, by the links that touch the ground
        header = {"header": {"frame_id": base_frame}}
        zeros12 = [0.0] * cv.NUM_JOINTS
        self.clock = Encoder("rosgraph_msgs/msg/Clock", {}, {"stamp": "clock"})
        self.joints = Encoder(
            "sensor_msgs/msg/JointState",
            # the URDF's names and signs (a1_core.convention)
            {**header, "name": list(cv.JOINT_STATE_NAMES), "position": zeros12, "velocity": zeros12, "effort": zeros12},
            {"stamp": STAMP, "position": "position", "velocity": "velocity", "effort": "effort"},
        )
        self.imu = Encoder(
            "sensor_msgs/msg/Imu",
            header,
            {"stamp": STAMP, "orientation": "orientation", "gyro": "angular_velocity", "accel": "linear_acceleration"},
        )
        self.contacts = Encoder(
            "a1_msgs/msg/FootContacts",
            {
                "header": {"frame_id": world_frame},
                "leg_names": list(cv.LEG_NAMES),
                "force": [{}] * len(cv.LEG_NAMES),
                "contact": [0.0] * len(cv.LEG_NAMES),
            },
            {"stamp": STAMP, "force": "force", "contact": "contact"},
        )
        self.odom = Encoder(
            "nav_msgs/msg/Odometry",
            {"header": {"frame_id": world_frame}, "child_frame_id": base_frame},
            {
                "stamp": STAMP,
                "position": "pose.pose.position",
                "orientation": "pose.pose.orientation",
                "linear": "twist.twist.linear",
                "angular": "twist.twist.angular",
            },
        )

    FEET_ENCODERS_KEPT = 256  # sets of touching links an encoder is kept for (a handful occur in practice)

    def ground_truth_feet(self, ns: int, truth: GroundTruth) -> bytes:
        """a1_msgs/GroundTruthFeet bytes equal to ros_io.ground_truth_feet_msg's. The names of the links that touch
        the ground are its only variable-length part: one encoder per set of them."""
        links = tuple(truth.contact_links)
        encoder = self._feet.get(links)
        if encoder is None:
            if len(self._feet) >= self.FEET_ENCODERS_KEPT:
                self._feet.clear()
            encoder = self._feet[links] = Encoder(
                "a1_msgs/msg/GroundTruthFeet",
                {
                    "header": {"frame_id": self._world_frame},
                    "leg_names": list(cv.LEG_NAMES),
                    "position": [{}] * len(cv.LEG_NAMES),
                    "in_contact": [False] * len(cv.LEG_NAMES),
                    "contact_links": list(links),
                },
                {"stamp": STAMP, "position": "position", "in_contact": "in_contact", "body": "body_ground_contact"},
            )
        return encoder.pack(
            stamp=stamp_fields(ns),
            position=_floats(np.asarray(truth.foot_positions).ravel()),
            in_contact=[bool(c) for c in truth.foot_contacts],
            body=(bool(truth.body_ground_contact),),
        )

    def odometry(
        self, ns: int, position: np.ndarray, orientation: np.ndarray, linear_world: np.ndarray, angular: np.ndarray
    ) -> bytes:
        """nav_msgs/Odometry bytes equal to ros_io.odometry_msg's (twist in the base frame)."""
        linear, angular = base_twist(orientation, linear_world, angular)
        return self.odom.pack(
            stamp=stamp_fields(ns),
            position=_floats(position),
            orientation=_floats(orientation),
            linear=linear.tolist(),
            angular=angular.tolist(),
        )

    def sample(self, ns: int, raw: RawSensors, contact: np.ndarray) -> tuple[bytes, bytes, bytes, bytes]:
        """(clock, joint_states, imu, foot_contacts) bytes for the sample at `ns`."""
        stamp = stamp_fields(ns)
        return (
            self.clock.pack(stamp=stamp),
            self.joints.pack(
                stamp=stamp,
                position=(cv.SIGN * raw.joint_position).tolist(),
                velocity=(cv.SIGN * raw.joint_velocity).tolist(),
                effort=(cv.SIGN * raw.joint_torque).tolist(),
            ),
            self.imu.pack(
                stamp=stamp,
                orientation=raw.imu_orientation.tolist(),
                gyro=raw.imu_angular_velocity.tolist(),
                accel=raw.imu_linear_acceleration.tolist(),
            ),
            self.contacts.pack(stamp=stamp, force=raw.foot_forces.ravel().tolist(), contact=_floats(contact)),
        )


class FeedbackEncoders:
    """a1_msgs/FeedbackState per (state name, size): the estimator's ten messages per sample."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        self._encoders: dict[tuple[str, int], Encoder] = {}

    def pack(self, name: str, ns: int, step: int, values: np.ndarray) -> bytes:
        key = (name, len(values))
        encoder = self._encoders.get(key)
        if encoder is None:
            prototype = {"header": {"frame_id": self.frame_id}, "name": name, "values": [0.0] * len(values)}
            blocks = {"stamp": STAMP, "step": "step"} | ({"values": "values"} if len(values) else {})
            encoder = self._encoders[key] = Encoder("a1_msgs/msg/FeedbackState", prototype, blocks)
        fields: dict[str, Sequence[float]] = {"stamp": stamp_fields(ns), "step": (int(step),)}
        if len(values):
            fields["values"] = _floats(values)
        return encoder.pack(**fields)


@dataclass(frozen=True)
class FeedbackSample:
    """A decoded FeedbackState: what the policy node needs, without building a Python message."""

    stamp_ns: int
    name: str
    step: int
    values: np.ndarray


_FEEDBACK = Decoder("a1_msgs/msg/FeedbackState", (STAMP, "name", "step", "values"))


def decode_feedback_state(data: bytes) -> FeedbackSample:
    """Decode serialised a1_msgs/FeedbackState bytes (XCDR1 or XCDR2, either byte order); bytes that
    are not a whole message raise ValueError."""
    stamp, name, step, values = _FEEDBACK.decode(data)
    return FeedbackSample(_stamp_ns(stamp), name, int(step), values)  # native float64 from the codec


class SamplesEncoder:
    """a1_msgs/SensorSamples from a1_core.sensor_samples.sample_arrays' arrays, with one encoder per number of
    samples (one in realtime, a control period's in lockstep): a struct pack per field instead of rclpy's
    message conversion and serialiser (about half the cost)."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        self._by_count: dict[int, Encoder] = {}

    def _encoder(self, count: int) -> Encoder:
        encoder = self._by_count.get(count)
        if encoder is None:
            prototype = {
                "header": {"frame_id": self.frame_id},
                "episode_start_ns": 0,
                "stamp_ns": [0] * count,
                **{name: [0.0] * (count * width) for name, width in SAMPLE_FIELDS},
            }
            blocks = {"stamp": STAMP, "episode": "episode_start_ns", "stamp_ns": "stamp_ns"}
            blocks |= {name: name for name, _ in SAMPLE_FIELDS}
            encoder = self._by_count[count] = Encoder("a1_msgs/msg/SensorSamples", prototype, blocks)
        return encoder

    def pack(self, arrays: Mapping[str, np.ndarray], episode_start_ns: int) -> bytes:
        """The message of one or more samples of the episode that started at `episode_start_ns`; header.stamp is
        the last sample's."""
        stamps = np.asarray(arrays["stamp_ns"], dtype=np.int64)
        if stamps.size == 0:
            raise ValueError("a SensorSamples message carries at least one sample")
        fields: dict[str, Sequence[float] | Sequence[int]] = {
            "stamp": stamp_fields(int(stamps[-1])),
            "episode": (int(episode_start_ns),),
            "stamp_ns": stamps.tolist(),
        }
        for name, width in SAMPLE_FIELDS:
            values = np.asarray(arrays[name], dtype=np.float64).ravel()
            if values.size != stamps.size * width:
                raise ValueError(f"{name} holds {values.size} values for {stamps.size} samples of {width}")
            fields[name] = values.tolist()
        return self._encoder(int(stamps.size)).pack(**fields)


_SAMPLES = Decoder("a1_msgs/msg/SensorSamples", ("episode_start_ns", "stamp_ns", *(name for name, _ in SAMPLE_FIELDS)))


def decode_sensor_samples(data: bytes) -> tuple[int, list[messages.SensorParts]]:
    """(episode start, the samples oldest first) of serialised a1_msgs/SensorSamples bytes (XCDR1 or XCDR2,
    either byte order); bytes that are not a whole message, or arrays that do not hold whole samples, raise
    ValueError."""
    episode_start, stamps, *arrays = _SAMPLES.decode(data)
    parts = messages.parts_from_sample_arrays(
        np.asarray(stamps, dtype=np.int64), dict(zip((name for name, _ in SAMPLE_FIELDS), arrays, strict=True))
    )
    return int(episode_start), parts


class Transform(Protocol):
    """A frame's pose in its parent's (a1_sim.robot_frames.FrameTransform)."""

    @property
    def parent(self) -> str: ...
    @property
    def child(self) -> str: ...
    @property
    def translation(self) -> np.ndarray: ...
    @property
    def rotation(self) -> np.ndarray: ...


class TransformsEncoder:
    """tf2_msgs/TFMessage of a fixed list of (parent, child) frames, all stamped alike: the message
    ros_io.tf_message builds, as a copy of fixed bytes and two struct packs per transform (building the
    Python message cost more than the simulator's every other write at a control instant)."""

    def __init__(self, pairs: Sequence[tuple[str, str]]) -> None:
        self.pairs = tuple(pairs)
        prototype = {"transforms": [{"header": {"frame_id": p}, "child_frame_id": c} for p, c in self.pairs]}
        blocks = {}
        for i in range(len(self.pairs)):
            blocks[f"stamp{i}"] = f"transforms[{i}].header.stamp"
            blocks[f"pose{i}"] = f"transforms[{i}].transform"  # translation, then rotation x, y, z, w
        self._encoder = Encoder("tf2_msgs/msg/TFMessage", prototype, blocks)

    def pack(self, ns: int, transforms: Sequence[Transform]) -> bytes:
        if len(transforms) != len(self.pairs):
            raise ValueError(f"{len(transforms)} transforms for an encoder of {len(self.pairs)}")
        stamp = stamp_fields(ns)
        fields: dict[str, Sequence[float] | Sequence[int]] = {}
        for i, (t, (parent, child)) in enumerate(zip(transforms, self.pairs, strict=True)):
            if (t.parent, t.child) != (parent, child):
                raise ValueError(f"transform {i} is {t.parent} -> {t.child}, not {parent} -> {child}")
            fields[f"stamp{i}"] = stamp
            fields[f"pose{i}"] = [*_floats(t.translation), *_floats(t.rotation)]
        return self._encoder.pack(**fields)


class FeedbackBundleEncoder:
    """a1_msgs/FeedbackStates: every state of a sample in one message (the states' names and sizes fixed
    by the first sample; another set of them makes a new layout)."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        self._encoder: Encoder | None = None
        self._layout: tuple[tuple[str, int], ...] = ()
        self._total = 0  # values in the layout

    def pack(self, ns: int, step: int, samples: Sequence[FeedbackSample]) -> bytes:
        layout = tuple((m.name, len(m.values)) for m in samples)
        if self._encoder is None or layout != self._layout:
            total = self._total = sum(size for _, size in layout)
            prototype = {
                "header": {"frame_id": self.frame_id},
                "names": [name for name, _ in layout],
                "sizes": [size for _, size in layout],
                "values": [0.0] * total,
            }
            blocks = {"stamp": STAMP, "step": "step"} | ({"values": "values"} if total else {})
            self._encoder, self._layout = Encoder("a1_msgs/msg/FeedbackStates", prototype, blocks), layout
        fields: dict[str, Sequence[float]] = {"stamp": stamp_fields(ns), "step": (int(step),)}
        if self._total:
            fields["values"] = np.concatenate(
                [np.asarray(m.values, dtype=np.float64).ravel() for m in samples]
            ).tolist()
        return self._encoder.pack(**fields)


_BUNDLE = Decoder("a1_msgs/msg/FeedbackStates", (STAMP, "step", "names", "sizes", "values"))


def decode_feedback_states(data: bytes) -> dict[str, FeedbackSample]:
    """Decode serialised a1_msgs/FeedbackStates bytes into one FeedbackSample per state, by name; bytes
    that are not a whole message, sizes that do not add up to the values, or a repeated name raise ValueError."""
    stamp, step, names, sizes, values = _BUNDLE.decode(data)
    if len(sizes) != len(names):
        raise CdrError(f"{len(names)} state names but {len(sizes)} sizes")
    if int(np.sum(sizes, dtype=np.int64)) != len(values):
        raise CdrError(
            f"the sizes add up to {int(np.sum(sizes, dtype=np.int64))} values, the message carries {len(values)}"
        )
    if len(set(names)) != len(names):
        raise CdrError(f"a state appears twice among {list(names)}")
    ns, k = _stamp_ns(stamp), int(step)
    out: dict[str, FeedbackSample] = {}
    start = 0
    for name, size in zip(names, sizes, strict=True):
        out[name] = FeedbackSample(ns, name, k, values[start : start + int(size)])
        start += int(size)
    return out


STEP_ARRAYS = ("observation", "network_output", "action", "joint_targets")  # PolicyStep's float64 arrays


class PolicyOutputEncoders:
    """/a1/joint_targets (the policy's, and the safe hold's) and /a1/policy_step for one policy layout."""

    def __init__(self, labels: list[str], sizes: list[int]) -> None:
        self.labels, self.sizes = list(labels), list(sizes)
        self._targets = {
            hold: Encoder(
                "a1_msgs/msg/JointTargets",
                {"joint_names": list(cv.JOINT_NAMES), "position": [0.0] * cv.NUM_JOINTS, "safe_hold": hold},
                {"stamp": STAMP, "step": "step", "position": "position"},
            )
            for hold in (False, True)
        }
        self._step: Encoder | None = None
        self._step_sizes: tuple[int, ...] = ()

    def targets(self, ns: int, step: int, q: np.ndarray, safe_hold: bool = False) -> bytes:
        """Serialised targets, clamped to the joint limits; `safe_hold` marks a hold (the last good command, or the
        measured pose before any) in place of the network's output."""
        position = cv.clamp_to_limits(q).tolist()
        return self._targets[safe_hold].pack(stamp=stamp_fields(ns), step=(int(step),), position=position)

    def policy_step(self, ns: int, step: int, obs, network_output, action, joint_targets) -> bytes:
        arrays = [np.asarray(a, dtype=np.float64).ravel() for a in (obs, network_output, action, joint_targets)]
        sizes = tuple(len(a) for a in arrays)
        if self._step is None or sizes != self._step_sizes:
            prototype = {"layout_names": self.labels, "layout_sizes": self.sizes}
            prototype |= {name: [0.0] * n for name, n in zip(STEP_ARRAYS, sizes, strict=True)}
            blocks = {"stamp": STAMP, "step": "step"} | {
                name: name for name, n in zip(STEP_ARRAYS, sizes, strict=True) if n
            }
            self._step, self._step_sizes = Encoder("a1_msgs/msg/PolicyStep", prototype, blocks), sizes
        fields = {name: a.tolist() for name, a in zip(STEP_ARRAYS, arrays, strict=True) if len(a)}
        return self._step.pack(stamp=stamp_fields(ns), step=(int(step),), **fields)


# the estimator's four inputs, as the tuples a1_core.messages' *_fields functions return (stamp first)
_INPUTS = {
    "joint_states": Decoder("sensor_msgs/msg/JointState", (STAMP, "name", "position", "velocity", "effort")),
    "imu": Decoder("sensor_msgs/msg/Imu", (STAMP, "orientation", "angular_velocity", "linear_acceleration")),
    "foot_contacts": Decoder("a1_msgs/msg/FootContacts", (STAMP, "force")),
    "odom": Decoder(
        "nav_msgs/msg/Odometry", (STAMP, "pose.pose.position", "pose.pose.orientation", "twist.twist.linear")
    ),
}
_FROM_MESSAGE = {
    "joint_states": messages.joint_fields,
    "imu": messages.imu_fields,
    "foot_contacts": messages.contact_fields,
    "odom": messages.odom_fields,
}
_PLAIN_CDR = (0, 1)  # encapsulation ids CDR_BE, CDR_LE


def decode_input(key: str, data: bytes, message_type=None) -> tuple:
    """The fields of serialised input `key` (joint_states, imu, foot_contacts or odom), stamp first, in ns.
    `message_type` decodes encapsulations other than plain CDR through rclpy. Bytes that are not a whole
    message raise ValueError naming the input."""
    if len(data) < 4 or data[0] != 0 or data[1] not in _PLAIN_CDR:
        if message_type is None or len(data) < 4:
            raise ValueError(f"{key} message has encapsulation {bytes(data[:2]).hex()}, not plain CDR")
        from rclpy.serialization import deserialize_message

        return _FROM_MESSAGE[key](deserialize_message(data, message_type))
    try:
        stamp, *fields = _INPUTS[key].decode(data)
    except CdrError as err:
        raise ValueError(f"{key}: {err}") from None
    return (_stamp_ns(stamp), *fields)
