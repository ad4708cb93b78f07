"""`estimator_node`: raw sensor topics in, the nine filtered feedback states (and phase) out.

Every sensor sample on the filter grid (`filter_rate_hz`, 500 Hz) passes the state filters; a sample
is complete when joint states, IMU, foot contacts and odometry with one stamp are all in, or when it
arrives in an a1_msgs/SensorSamples batch (lockstep simulation). The samples of a control period are
filtered one by one, in stamp order, when the control instant's sample completes them, so batched and
per-topic delivery give the same numbers. Each state then goes out on /a1/feedback/<name> tagged with
the control step counter k, which is the phase clock and what the policy answers.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Collection
from typing import cast

import numpy as np
import rclpy
from a1_core.estimator import EstimatorConfig, FeedbackEstimator
from a1_core.layouts import Layout
from a1_core.messages import (
    MessageError,
    assemble_parts,
    parts_from_samples_message,
    raw_sensors_from_parts,
    stamp_ns,
)
from a1_core.states import PHASE, STATE_NAMES
from a1_msgs.msg import FeedbackState, FootContacts, SensorSamples
from a1_ros import ros_io
from a1_ros.cdr_templates import FeedbackSample, FeedbackTemplates
from a1_ros.node_params import Param
from a1_ros.sensor_cdr import decode_input
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String

INPUTS = ("joint_states", "imu", "foot_contacts", "odom")
# besides the estimator settings (EstimatorConfig, which the policy's checkpoint owns)
PARAMETERS = {
    "sample_tolerance": Param(
        0.0005, "how early (s) a stamp may be and still count as the sample due", low=0.0, high=0.1
    ),
    "odom_max_age": Param(
        0.1, "the latest odometry up to this old (s) stands in for a sample's own", low=0.0, high=10.0
    ),
}


def known_parameters() -> set[str]:
    return set(EstimatorConfig().to_dict()) | set(PARAMETERS)


class EstimatorNode(Node):
    def __init__(self) -> None:
        super().__init__("a1_estimator")
        values = ros_io.declare_and_read(
            self, EstimatorConfig().to_dict(), owner="owned by the policy's checkpoint; a1-stack sets it; read at start"
        )
        self.config = EstimatorConfig.from_dict(values)
        # how early a stamp may be and still count as the sample due (sim stamps are exact; a driver's jitter)
        own = ros_io.declare_and_read(self, PARAMETERS)
        self.tolerance_ns = int(own["sample_tolerance"] * 1e9)
        # odometry is an external source (mocap, VIO, the sim's truth stream): when the sample's own
        # odometry has not come by the next driver cycle, the latest one up to this old is used
        self.odom_hold_ns = int(own["odom_max_age"] * 1e9)
        self._latest_odom: tuple[int, bytes] | None = None
        self._waiting_for_odom: int | None = None
        self.estimator = FeedbackEstimator(self.config, Layout.named("full", phase=True))
        self.period_ns = int(round(1e9 / self.config.control_rate_hz))  # control steps
        self.filter_period_ns = int(round(1e9 / self.config.filter_rate_hz))  # filtered samples
        self._pending: dict[int, dict[str, tuple]] = {}
        self._queue: list = []  # this control period's samples so far, oldest first
        self._batched = False  # samples come in a1_msgs/SensorSamples: the per-topic copies are ignored
        self._next_sample_ns: int | None = None  # next control instant
        self._next_filter_ns: int | None = None  # next sample the filters take
        self._last_taken_ns: int | None = None
        self._episode_start_ns: int | None = None
        self._last_sample_ns: int | None = None
        self._last_raw: tuple[int, object] | None = None
        self._published: list[FeedbackSample] = []  # the last sample's states, for re-sending
        self._published_data: list[bytes] = []  # and their serialised messages
        self._local: list[tuple[Callable[[str, FeedbackSample], None], Collection[str]]] = []
        self.templates = FeedbackTemplates(ros_io.BASE_FRAME)
        # how the inputs are made, latched: a policy node checks it against its checkpoint before acting
        self.pub_config = self.create_publisher(String, ros_io.TOPICS["estimator_config"], ros_io.LATCHED_QOS)
        self.pub_config.publish(String(data=json.dumps(self.config.to_dict(), sort_keys=True)))
        self.pubs = {
            name: self.create_publisher(FeedbackState, ros_io.feedback_topic(name), ros_io.STATE_QOS)
            for name in (*STATE_NAMES, PHASE)
        }
        self.types = {"joint_states": JointState, "imu": Imu, "foot_contacts": FootContacts, "odom": Odometry}
        for key, msg_type in self.types.items():
            # raw: the stamp is read from the CDR bytes, and only samples that can be used are decoded,
            # straight from the bytes (a1_ros.sensor_cdr)
            self.create_subscription(
                msg_type,
                ros_io.TOPICS[key],
                cast(Callable[[bytes], None], lambda data, k=key: self._on_raw(k, data)),
                ros_io.SENSOR_INPUT_QOS,
                raw=True,
            )
        self.create_subscription(SensorSamples, ros_io.TOPICS["sensor_samples"], self._on_samples, ros_io.SAMPLES_QOS)
        self.create_subscription(Header, ros_io.TOPICS["episode"], self._on_episode, ros_io.COMMAND_QOS)
        self.get_logger().info(
            f"filtering at {self.config.filter_rate_hz:g} Hz ({self.config.cutoff_hz:g} Hz low-pass), states at "
            f"{self.config.control_rate_hz:g} Hz, velocity from {self.config.velocity_source}"
        )

    def _on_episode(self, msg: Header) -> None:
        """A new episode (simulator reset): the next sample at or after its start initialises."""
        start = stamp_ns(msg)
        if self._episode_start_ns == start:
            return
        self._episode_start_ns = start
        self._pending = {k: v for k, v in self._pending.items() if k >= start}
        last = self._last_raw
        if last is not None and last[0] >= start:
            # its first sample arrived before this notice and was taken as a continuation: redo it
            self._start(last[0], last[1])
        else:
            self._last_sample_ns = None

    def _due(self, stamp: int) -> bool:
        """Whether a sample with this stamp is the next one the filters take."""
        return self._last_sample_ns is None or stamp >= self._grid(self._next_filter_ns) - self.tolerance_ns

    def _on_samples(self, msg: SensorSamples) -> None:
        """A batch of samples (lockstep): each goes through the same path as a sample assembled from topics."""
        self._batched = True
        try:
            parts = parts_from_samples_message(msg)
        except MessageError as err:
            self.get_logger().error(f"dropped a sensor_samples message: {err}", throttle_duration_sec=1.0)
            return
        if parts and parts[-1].stamp_ns == self._last_sample_ns:  # the simulator re-sent: re-send the answer
            self._deliver_local()
            self._publish_dds()
            return
        for part in parts:
            stamp = part.stamp_ns
            if self._episode_start_ns is not None and stamp < self._episode_start_ns:
                continue
            if self._last_sample_ns is not None and (not self._due(stamp) or stamp <= self._grid(self._last_taken_ns)):
                continue
            try:
                raw = raw_sensors_from_parts(part)
            except MessageError as err:
                self.get_logger().error(f"dropped sample at {stamp} ns: {err}", throttle_duration_sec=1.0)
                return
            self._take(stamp, raw)

    def _on_raw(self, key: str, data: bytes) -> None:
        if self._batched:
            return
        stamp = ros_io.header_stamp_ns(data)
        if key == "odom" and (self._latest_odom is None or stamp >= self._latest_odom[0]):
            self._latest_odom = (stamp, data)
        elif key == "joint_states" and self._waiting_for_odom is not None and stamp > self._waiting_for_odom:
            self._sample_with_held_odom()
        if stamp == self._last_sample_ns or self._due(stamp):
            fields = self._decode(key, data)
            if fields is not None:
                self._on_input(key, fields)

    def _decode(self, key: str, data: bytes) -> tuple | None:
        try:
            return decode_input(key, data, self.types[key])
        except ValueError as err:
            self.get_logger().error(f"dropped a {key} message: {err}", throttle_duration_sec=1.0)
            return None

    def _on_input(self, key: str, fields: tuple) -> None:
        """One input's fields (stamp first, see a1_core.messages.joint_fields & co.)."""
        stamp = fields[0]
        if self._episode_start_ns is not None and stamp < self._episode_start_ns:
            return
        if self._last_sample_ns is not None and stamp == self._last_sample_ns:
            if key == "joint_states":  # the simulator re-sent a sample: re-send our answer to it
                self._deliver_local()
                self._publish_dds()
            return
        self._pending.setdefault(stamp, {})[key] = fields
        self._try_sample(stamp)

    def _sample_with_held_odom(self) -> None:
        """The driver moved on without this sample's odometry: use the latest one if it is recent enough."""
        stamp, self._waiting_for_odom = self._waiting_for_odom, None
        if stamp is None:  # nothing waits (the caller checks): as before, no sample to complete
            return
        sample = self._pending.get(stamp)
        held = self._latest_odom
        if sample is None or held is None or held[0] > stamp or stamp - held[0] > self.odom_hold_ns:
            return
        odom = self._decode("odom", held[1])
        if odom is not None:
            sample["odom"] = odom
            self._try_sample(stamp)

    def _try_sample(self, stamp: int) -> None:
        sample = self._pending.get(stamp)
        if sample is None or len(sample) < len(INPUTS):
            if sample is not None and len(sample) == len(INPUTS) - 1 and "odom" not in sample:
                self._waiting_for_odom = stamp
            return
        if self._waiting_for_odom == stamp:
            self._waiting_for_odom = None
        for old in [k for k in self._pending if k <= stamp]:
            del self._pending[old]
        first = self._last_sample_ns is None
        if not first and (
            stamp <= self._grid(self._last_taken_ns) or stamp < self._grid(self._next_filter_ns) - self.tolerance_ns
        ):
            return  # between the samples the filters take, or already taken
        try:
            raw = raw_sensors_from_parts(assemble_parts(*(sample[k] for k in INPUTS)))
        except MessageError as err:
            self.get_logger().error(f"dropped sample at {stamp} ns: {err}", throttle_duration_sec=1.0)
            return
        self._take(stamp, raw)

    @staticmethod
    def _grid(ns: int | None) -> int:
        """A sample-grid time (`_last_taken_ns`, `_next_filter_ns`, `_next_sample_ns`): `_start` sets all of
        them with the episode's first sample, before any caller reads one."""
        if ns is None:
            raise RuntimeError("the sample grid is read before the first sample set it")
        return ns

    @staticmethod
    def _next_on_grid(grid_ns: int, period_ns: int, stamp: int, tolerance_ns: int) -> int:
        """The first grid point after `stamp`: sample times stay on a grid anchored at the episode's first
        sample, so a late or lost sample shifts neither the filter nor the phase clock."""
        grid_ns += period_ns
        while grid_ns <= stamp + tolerance_ns:
            grid_ns += period_ns
        return grid_ns

    def _start(self, stamp: int, raw) -> None:
        """The episode's first sample: the filters start from it, and it is control step 0."""
        self.estimator.reset(raw)
        self._queue = []
        self._last_raw = (stamp, raw)
        self._last_sample_ns = self._last_taken_ns = stamp
        self._next_filter_ns = self._next_on_grid(stamp, self.filter_period_ns, stamp, self.tolerance_ns)
        self._next_sample_ns = self._next_on_grid(stamp, self.period_ns, stamp, self.tolerance_ns)
        self._publish(stamp)

    def _take(self, stamp: int, raw) -> None:
        """One complete sample, in stamp order, due for the filters; at a control instant, the step's states."""
        if self._last_sample_ns is None:
            self._start(stamp, raw)
            return
        self._queue.append(raw)
        self._last_raw = (stamp, raw)
        self._last_taken_ns = stamp
        self._next_filter_ns = self._next_on_grid(
            self._grid(self._next_filter_ns), self.filter_period_ns, stamp, self.tolerance_ns
        )
        if stamp < self._grid(self._next_sample_ns) - self.tolerance_ns:
            return
        self.estimator.update(self._queue)
        self._queue = []
        self._last_sample_ns = stamp
        self._next_sample_ns = self._next_on_grid(
            self._grid(self._next_sample_ns), self.period_ns, stamp, self.tolerance_ns
        )
        self._publish(stamp)

    def _publish(self, stamp: int) -> None:
        """One FeedbackState per state and the phase, packed into pre-serialised templates."""
        values = dict(self.estimator.states)
        values[PHASE] = self.estimator.phase()
        step = self.estimator.step_count
        self._published = [
            FeedbackSample(stamp, name, step, np.array(value, dtype=np.float64)) for name, value in values.items()
        ]
        self._deliver_local()  # before packing: a composed policy answers first
        self._published_data = [self.templates.pack(m.name, m.stamp_ns, m.step, m.values) for m in self._published]
        self._publish_dds()

    def connect_local(self, callback: Callable[[str, FeedbackSample], None], names: Collection[str]) -> None:
        """Hand the named feedback states to `callback` in this process, as intra-process communication
        would: the values the messages carry (float64, so exactly what a subscriber decodes), before
        they go out over DDS, so a composed policy answers without a DDS round trip through itself."""
        self._local.append((callback, frozenset(names)))

    def _deliver_local(self) -> None:
        """The last sample's states to the in-process subscribers."""
        for callback, names in self._local:
            for sample in self._published:
                if sample.name in names:
                    callback(sample.name, sample)

    def _publish_dds(self) -> None:
        """The last sample's serialised states on their topics."""
        for sample, data in zip(self._published, self._published_data, strict=True):
            self.pubs[sample.name].publish(data)


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    ros_io.spin_until_shutdown(ros_io.create_or_exit("estimator_node", EstimatorNode))


if __name__ == "__main__":
    main()
