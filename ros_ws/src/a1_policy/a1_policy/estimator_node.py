"""`estimator_node`: raw sensor topics in, the nine filtered feedback states (and phase) out.

Every sensor sample on the filter grid (`filter_rate_hz`, 500 Hz) passes the state filters; which samples
those are, and when a control step is complete, is decided by `a1_core.sample_sync.SampleSync` (ROS-free,
unit-tested): a sample is complete when joint states, IMU, foot contacts and odometry with one stamp are all
in, or when it arrives in an a1_msgs/SensorSamples batch (the simulator, both modes). The states then go out tagged
with the control step counter k, which is the phase clock and what the policy answers: all of them in one
/a1/feedback_states message (what a policy node reads), then each on /a1/feedback/<name> while that topic has
a subscriber (a recorder, a plot). This node only decodes, publishes and re-sends.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Collection
from typing import cast

import numpy as np
import rclpy
from a1_core.estimator import EstimatorConfig, FeedbackEstimator
from a1_core.layouts import Layout
from a1_core.messages import stamp_ns
from a1_core.sample_sync import SampleSync
from a1_core.states import PHASE, STATE_NAMES
from a1_msgs.msg import FeedbackState, FeedbackStates, FootContacts, SensorSamples
from a1_ros import ros_io
from a1_ros.wire import FeedbackBundleEncoder, FeedbackEncoders, FeedbackSample, decode_input, decode_sensor_samples
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String

from a1_policy.node_parameters import ESTIMATOR_PARAMETERS, RECORDER_WAIT_S, TRAINED_SETTINGS

PARAMETERS = ESTIMATOR_PARAMETERS


class EstimatorNode(Node):
    NAME = ros_io.NODE_NAMES["estimator"]

    def __init__(self) -> None:
        super().__init__(self.NAME)
        values = ros_io.declare_and_read(self, TRAINED_SETTINGS)
        self.config = EstimatorConfig.from_dict(values)
        own = ros_io.declare_and_read(self, PARAMETERS)
        self.estimator = FeedbackEstimator(self.config, Layout.named("full", phase=True))
        self.sync = SampleSync(
            self.estimator,
            # how early a stamp may be and still count as the sample due (sim stamps are exact; a driver's jitter)
            tolerance_ns=int(own["sample_tolerance"] * 1e9),
            # odometry is an external source (mocap, VIO, the sim's truth stream): when the sample's own
            # odometry has not come by the next driver cycle, the latest one up to this old is used
            odom_hold_ns=int(own["odom_max_age"] * 1e9),
            decode=self._decode,
            on_step=self._publish,
            on_resend=self._resend,
            log_error=lambda text: self.get_logger().error(text, throttle_duration_sec=1.0),
            log_warning=lambda text: self.get_logger().warning(text, throttle_duration_sec=5.0),
        )
        # the per-state topics are volatile and written only while subscribed: with a recorder expected, nothing
        # goes out before it has matched them all (or the deadline passed), so its bag misses no early step
        self._recorder_deadline = time.monotonic() + RECORDER_WAIT_S if own["wait_for_recorder"] else None
        self._recorder = ros_io.full_node_name(self, own["recorder_node"])  # by name: an echo is not the recorder
        self._published: list[FeedbackSample] = []  # the last sample's states, for re-sending
        self._published_data: list[bytes | None] = []  # and their serialised messages, once packed
        self._local: list[tuple[Callable[[str, FeedbackSample], None], Collection[str]]] = []
        self.encoders = FeedbackEncoders(ros_io.BASE_FRAME)
        self.bundle_encoder = FeedbackBundleEncoder(ros_io.BASE_FRAME)
        self._bundle_data: bytes | None = None
        # how the inputs are made, latched: a policy node checks it against its checkpoint before acting
        self.pub_config = self.create_publisher(String, ros_io.TOPICS["estimator_config"], ros_io.LATCHED_QOS)
        self.pub_config.publish(String(data=json.dumps(self.config.to_dict(), sort_keys=True)))
        # what a policy node reads: every state of the sample in one write (a write costs 0.04-0.1 ms here)
        self.pub_bundle = self.create_publisher(FeedbackStates, ros_io.TOPICS["feedback_states"], ros_io.STATE_QOS)
        # one topic per state, for tools, plots and recorders: streamed, and written only while subscribed
        self.pubs = {
            name: self.create_publisher(FeedbackState, ros_io.feedback_topic(name), ros_io.PER_STATE_QOS)
            for name in (*STATE_NAMES, PHASE)
        }
        # a driver's episode notices (the simulator's sample batches also name their episode's start)
        self.create_subscription(Header, ros_io.TOPICS["episode"], self._on_episode, ros_io.COMMAND_QOS)
        self.types = {"joint_states": JointState, "imu": Imu, "foot_contacts": FootContacts, "odom": Odometry}
        self._sensor_subs = []
        for key, msg_type in self.types.items():
            # raw: the stamp is read from the CDR bytes, and only samples that can be used are decoded,
            # straight from the bytes (a1_ros.wire)
            sub = self.create_subscription(
                msg_type,
                ros_io.TOPICS[key],
                cast(Callable[[bytes], None], lambda data, k=key: self._on_raw(k, data)),
                ros_io.SENSOR_INPUT_QOS,
                raw=True,
            )
            self._sensor_subs.append(sub)
        self.create_subscription(  # raw: decoded straight from the bytes, every sample (a1_ros.wire)
            SensorSamples,
            ros_io.TOPICS["sensor_samples"],
            cast(Callable[[bytes], None], self._on_samples),
            ros_io.SAMPLES_QOS,
            raw=True,
        )
        self.get_logger().info(
            f"filtering at {self.config.filter_rate_hz:g} Hz ({self.config.cutoff_hz:g} Hz low-pass), states at "
            f"{self.config.control_rate_hz:g} Hz, velocity from {self.config.velocity_source}"
        )

    def _on_episode(self, msg: Header) -> None:
        self.sync.episode(stamp_ns(msg))

    def _on_samples(self, data: bytes) -> None:
        try:
            episode_start, parts = decode_sensor_samples(data)
        except ValueError as err:  # not a whole message (CdrError), or not whole samples (MessageError)
            self.sync.batched = True
            self.get_logger().error(f"dropped a sensor_samples message: {err}", throttle_duration_sec=1.0)
            return
        self.sync.samples(parts, episode_start)
        if self._sensor_subs:  # batches from now on: their per-topic copies need not even be delivered here
            for sub in self._sensor_subs:
                self.destroy_subscription(sub)
            self._sensor_subs = []
            self.get_logger().info(
                f"samples come batched on {ros_io.TOPICS['sensor_samples']}: per-topic sensor inputs closed"
            )

    def _on_raw(self, key: str, data: bytes) -> None:
        if not self.sync.batched:  # (the per-topic copies of batched samples are ignored)
            self.sync.message(key, ros_io.header_stamp_ns(data), data)

    def _decode(self, key: str, data: bytes) -> tuple | None:
        try:
            return decode_input(key, data, self.types[key])
        except ValueError as err:
            self.get_logger().error(f"dropped a {key} message: {err}", throttle_duration_sec=1.0)
            return None

    def _resend(self) -> None:
        """The simulator re-sent a sample it had no answer to: the last states again."""
        if self._published:
            self._send()

    def _publish(self, stamp: int) -> None:
        """The sample's states as one FeedbackStates and one FeedbackState each, packed by the codec (a1_ros.wire)."""
        values = dict(self.estimator.states)
        values[PHASE] = self.estimator.phase()
        step = self.estimator.step_count
        self._published = [
            FeedbackSample(stamp, name, step, np.array(value, dtype=np.float64)) for name, value in values.items()
        ]
        self._published_data = [None] * len(self._published)
        self._bundle_data = None
        self._send()

    def _send(self) -> None:
        """The last sample's states: to a composed policy, then in the one message a policy in another process
        waits for, then on the per-state topics; packed once, when first sent."""
        if not self._recorder_listens():
            return  # unsent: the lockstep simulator sends the sample again
        self._deliver_local()  # before packing: a composed policy answers first
        if self._bundle_data is None:
            first = self._published[0]
            self._bundle_data = self.bundle_encoder.pack(first.stamp_ns, first.step, self._published)
        self.pub_bundle.publish(self._bundle_data)
        self._publish_states()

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

    def _recorder_listens(self) -> bool:
        """Whether a recorder takes every per-state topic (always, without `wait_for_recorder`); past the deadline
        the wait ends with a warning."""
        if self._recorder_deadline is None:
            return True
        if all(
            not ros_io.peers_not_taking(self, pub, ros_io.feedback_topic(name), [self._recorder])
            for name, pub in self.pubs.items()
        ):
            self._recorder_deadline = None
            return True
        if time.monotonic() > self._recorder_deadline:
            self.get_logger().warning(
                f"{self._recorder} did not take every per-state topic in {RECORDER_WAIT_S:g} s; running "
                "(recorder_node names the recorder waited for)"
            )
            self._recorder_deadline = None
            return True
        return False

    def _publish_states(self) -> None:
        """The last sample's states on the per-state topics that have a subscriber (each packed once), after the
        one message a policy waits for. Ten writes to nobody cost the policy's step more than the one it reads
        (a write costs 0.04-0.1 ms here, and they compete for the two cores at the moment the policy works)."""
        for i, sample in enumerate(self._published):
            pub = self.pubs[sample.name]
            if pub.get_subscription_count() == 0:
                continue
            data = self._published_data[i]
            if data is None:
                data = self._published_data[i] = self.encoders.pack(
                    sample.name, sample.stamp_ns, sample.step, sample.values
                )
            pub.publish(data)


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    ros_io.spin_until_shutdown(ros_io.create_or_exit(EstimatorNode.NAME, EstimatorNode))


if __name__ == "__main__":
    main()
