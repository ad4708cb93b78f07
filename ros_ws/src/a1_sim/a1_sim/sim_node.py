"""`sim_node`: the A1 simulation as a ROS 2 node, like a robot driver with ground truth on top.

Publishes joint states, IMU, foot contacts, odometry, ground truth and /clock; applies
/a1/joint_targets through the PD loop. Sensors are sampled at `publish_rate_hz` (500 Hz); what the
estimator reads is /a1/sensor_samples (whole samples, one message instead of four per sample), and the
standard sensor topics, ground truth and /tf are written only while something subscribes to them (a
recorder, RViz, a plot): a write costs 0.04-0.1 ms here, and nobody reading it is still a write. Modes:
- lockstep: advances one control period only once the targets answering the last published
  control step have arrived (deterministic, as fast as the CPU allows). The period's samples go
  out together in one /a1/sensor_samples message, and the sensor topics carry the control instant's
  sample; while waiting it re-publishes the last ones so a lost message cannot stall the graph.
- realtime: free-running at wall-clock rate, every sample as it happens (a one-sample
  /a1/sensor_samples, then the sensor topics); the latest targets apply whenever they arrive.
"""

from __future__ import annotations

import contextlib
import threading
import time
from typing import Any

import numpy as np
import rclpy
from a1_core import convention as cv
from a1_core.contact import ContactModel
from a1_core.poses import InitialPose
from a1_core.rotations import quat_to_matrix
from a1_core.sensor_samples import sample_arrays
from a1_core.sensors import RawSensors
from a1_msgs.msg import JointTargets, SensorSamples
from a1_ros import ros_io
from a1_ros.wire import SamplesEncoder, SensorEncoders, TransformsEncoder
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header, String
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage

from a1_sim.config import SimConfig
from a1_sim.robot_frames import RobotFrames, robot_description
from a1_sim.sim_parameters import INITIAL_POSE_PARAMETERS, MODES, PARAMETERS, SIM_PARAMETERS
from a1_sim.simulator import A1_URDF, A1Simulator


class SimNode(Node):
    NAME = ros_io.NODE_NAMES["sim"]

    def __init__(self) -> None:
        super().__init__(self.NAME)
        params = ros_io.declare_and_read(self, PARAMETERS)
        sim_values = ros_io.declare_and_read(self, SIM_PARAMETERS, "sim.")
        pose_values = ros_io.declare_and_read(self, INITIAL_POSE_PARAMETERS, "initial_pose.")
        if params["mode"] not in MODES:
            raise ValueError(f"parameter mode '{params['mode']}' must be one of {MODES}")
        self.mode = params["mode"]
        self.config = SimConfig.from_dict(ros_io.unflatten(sim_values))
        pose_kwargs: dict[str, Any] = {
            k: (np.asarray(v, dtype=np.float64) if k == "joints" else v) for k, v in pose_values.items()
        }
        self.pose = InitialPose(**pose_kwargs)
        rate = params["publish_rate_hz"]
        ticks = self.config.physics_rate_hz / rate
        if abs(ticks - round(ticks)) > 1e-9 or self.config.ticks_per_control % round(ticks):
            raise ValueError(
                f"publish_rate_hz {rate} must divide the physics rate and be a multiple of the "
                f"control rate {self.config.control_rate_hz}"
            )
        self.ticks_per_publish = int(round(ticks))
        truth_rate = params["truth_rate_hz"] or rate
        truth_ticks = self.config.physics_rate_hz / truth_rate
        if (
            abs(truth_ticks - round(truth_ticks)) > 1e-9
            or round(truth_ticks) % self.ticks_per_publish
            or self.config.ticks_per_control % round(truth_ticks)
        ):
            raise ValueError(
                f"truth_rate_hz {truth_rate} must lie between the control rate {self.config.control_rate_hz} and "
                f"publish_rate_hz {rate}, dividing both evenly (0: the publish rate)"
            )
        self.ticks_per_truth = int(round(truth_ticks))
        self.wait_for_subscribers = int(params["wait_for_subscribers"])
        self.wait_for_recorder = bool(params["wait_for_recorder"])
        self.wait_for_saliency = bool(params["wait_for_saliency"])
        self.recorder = ros_io.full_node_name(self, params["recorder_node"])
        self.saliency = ros_io.full_node_name(self, params["saliency_node"])
        self.wait_timeout = params["wait_timeout"]
        self.duration = params["duration"]
        self.resend_period = params["resend_period"]
        self.contact = ContactModel("sigmoid", params["contact_c1"], params["contact_c2"])
        self.tick_ns = int(round(1e9 / self.config.physics_rate_hz))
        self.encoders = SensorEncoders(ros_io.BASE_FRAME, ros_io.WORLD_FRAME)
        self.samples_encoder = SamplesEncoder(ros_io.BASE_FRAME)

        qos = ros_io.SENSOR_QOS
        self.pub_joints = self.create_publisher(ros_io.JointState, ros_io.TOPICS["joint_states"], qos)
        self.pub_imu = self.create_publisher(ros_io.Imu, ros_io.TOPICS["imu"], qos)
        self.pub_contacts = self.create_publisher(ros_io.FootContacts, ros_io.TOPICS["foot_contacts"], qos)
        self.pub_odom = self.create_publisher(ros_io.Odometry, ros_io.TOPICS["odom"], qos)
        self.pub_samples = self.create_publisher(SensorSamples, ros_io.TOPICS["sensor_samples"], ros_io.SAMPLES_QOS)
        self._period_samples: list[tuple[int, RawSensors, np.ndarray]] = []  # read since the last batch
        self._samples_data: bytes | None = None  # and their last message, for re-sending
        self.pub_gt_odom = self.create_publisher(ros_io.Odometry, ros_io.TOPICS["ground_truth_odom"], qos)
        self.pub_gt_feet = self.create_publisher(ros_io.GroundTruthFeet, ros_io.TOPICS["ground_truth_feet"], qos)
        self.pub_clock = self.create_publisher(Clock, ros_io.TOPICS["clock"], 10)
        self.pub_episode = self.create_publisher(Header, ros_io.TOPICS["episode"], ros_io.COMMAND_QOS)
        self.create_subscription(JointTargets, ros_io.TOPICS["joint_targets"], self._on_targets, ros_io.COMMAND_QOS)
        self.create_service(Trigger, "~/reset", self._on_reset)

        self.sim = A1Simulator(self.config)
        # the robot as tools see it: the URDF PyBullet loads, latched, and its frames on /tf and /tf_static
        self.frames = RobotFrames(self.sim.joint_tree())
        self.tf_encoder = TransformsEncoder(self.frames.dynamic_pairs)
        self.tf_static_encoder = TransformsEncoder(self.frames.static_pairs)
        self.pub_tf = self.create_publisher(TFMessage, ros_io.TOPICS["tf"], ros_io.TF_QOS)
        self.pub_tf_static = self.create_publisher(TFMessage, ros_io.TOPICS["tf_static"], ros_io.LATCHED_QOS)
        self.pub_description = self.create_publisher(String, ros_io.TOPICS["robot_description"], ros_io.LATCHED_QOS)
        self.pub_description.publish(String(data=robot_description(A1_URDF)))
        self._static_sent = False
        self._lock = threading.Condition()
        self._targets: dict[int, np.ndarray] = {}
        self._latest_target: np.ndarray | None = None
        self._reset_requested = False
        self.episode_offset_ns = 0
        self._episode_started = False  # (the first episode starts at stamp 0)
        self.control_step = 0
        self.finished = threading.Event()
        self.run_started = time.monotonic()
        self.resends = 0
        self.physics_s = self.publish_s = self.wait_s = 0.0  # lockstep wall time split, for the run's summary
        self.get_logger().info(
            f"mode {self.mode}, scenario {self.config.scenario}, publishing at {rate:g} Hz, "
            f"control {self.config.control_rate_hz:g} Hz"
        )

    # ------------------------------------------------------------------ callbacks
    def _on_targets(self, msg: JointTargets) -> None:
        try:
            names = list(msg.joint_names)
            if names != list(cv.JOINT_NAMES):
                raise ValueError(f"joint names {names} are not the canonical order")
            q = np.asarray(msg.position, dtype=np.float64)
            if q.shape != (12,) or not np.all(np.isfinite(q)):
                raise ValueError("targets must be 12 finite values")
        except ValueError as err:
            self.get_logger().error(f"ignored joint targets: {err}", throttle_duration_sec=1.0)
            return
        clamped = cv.clamp_to_limits(q)
        if not np.array_equal(clamped, q):  # the actuators stop at the limits; a sender should know it asked more
            worst = int(np.argmax(np.abs(clamped - q)))
            self.get_logger().warning(
                f"joint targets beyond the joint limits are clamped ({cv.JOINT_NAMES[worst]} asked {q[worst]:g} rad)",
                throttle_duration_sec=5.0,
            )
        with self._lock:
            self._targets[int(msg.step)] = q
            self._latest_target = q
            self._lock.notify_all()

    def _on_reset(self, request, response):
        if self.finished.is_set():
            response.success = False
            response.message = "the run is over (duration reached); start the simulator again"
            return response
        with self._lock:
            self._reset_requested = True
            self._lock.notify_all()
        response.success = True
        response.message = "reset to the initial pose at the next control step"
        return response

    # ------------------------------------------------------------------ publishing
    def now_ns(self) -> int:
        return self.episode_offset_ns + self.sim.tick * self.tick_ns

    def read_sample(self):
        """Read the sensors once (noise draws included), kept for the next sample batch."""
        raw = self.sim.read_sensors()
        velocity_base, _ = ros_io.base_twist(raw.imu_orientation, raw.base_linear_velocity, np.zeros(3))
        self._period_samples.append((self.now_ns(), raw, velocity_base))
        return raw

    def publish_samples(self) -> None:
        """The samples read since the last call (lockstep: the control period's; realtime: the one just read) as
        one a1_msgs/SensorSamples, before the sensor topics."""
        # each batch names its episode: its first one may reach the estimator before the episode notice
        self._samples_data = self.samples_encoder.pack(sample_arrays(self._period_samples), self.episode_offset_ns)
        self._period_samples = []
        self.pub_samples.publish(self._samples_data)

    def resend(self) -> None:
        """Lockstep: the last samples again, after `resend_period` without an answer."""
        if self._samples_data is not None:
            self.pub_samples.publish(self._samples_data)
        self.publish_sample(self._period_raw)

    def publish_sample(self, raw) -> None:
        """One sensor sample on the four sensor topics (odometry first, as a driver whose estimator assembles
        samples from them expects); ground truth only every `truth_rate_hz` (always at control instants), /tf at
        control instants. Each topic only while it has a subscriber, and only what is written is computed."""
        ns = self.now_ns()
        if self.pub_odom.get_subscription_count():
            angular = quat_to_matrix(raw.imu_orientation) @ raw.imu_angular_velocity  # the gyro, world axes
            self.pub_odom.publish(
                self.encoders.odometry(ns, raw.base_position, raw.imu_orientation, raw.base_linear_velocity, angular)
            )
        # /clock after the estimator's inputs: it samples by their stamps, not the clock
        sensors = (self.pub_joints, self.pub_imu, self.pub_contacts, self.pub_clock)
        wanted = [pub for pub in sensors if pub.get_subscription_count()]
        if wanted:
            clock, joints, imu, contacts = self.encoders.sample(ns, raw, self.contact(raw.foot_forces))
            for pub, data in zip(sensors, (joints, imu, contacts, clock), strict=True):
                if pub in wanted:
                    pub.publish(data)
        if self.sim.tick % self.ticks_per_truth:
            return
        control_instant = self.sim.tick % self.config.ticks_per_control == 0
        odom_wanted, feet_wanted = self.pub_gt_odom.get_subscription_count(), self.pub_gt_feet.get_subscription_count()
        if odom_wanted or feet_wanted:
            truth = self.sim.ground_truth()
            if odom_wanted:
                self.pub_gt_odom.publish(
                    self.encoders.odometry(
                        ns,
                        truth.base_position,
                        truth.base_orientation,
                        truth.base_linear_velocity,
                        truth.base_angular_velocity,
                    )
                )
            if feet_wanted:
                self.pub_gt_feet.publish(self.encoders.ground_truth_feet(ns, truth))
        if control_instant and (not self._static_sent or self.pub_tf.get_subscription_count()):
            frames = self.sim.link_frames()
            if not self._static_sent:  # latched: sent once, whoever joins later
                self.pub_tf_static.publish(self.tf_static_encoder.pack(ns, self.frames.static(frames)))
                self._static_sent = True
            if self.pub_tf.get_subscription_count():
                self.pub_tf.publish(
                    self.tf_encoder.pack(ns, self.frames.dynamic(frames, raw.base_position, raw.imu_orientation))
                )

    def start_episode(self) -> None:
        if self._episode_started:
            # one sample period after the last sample: a first sample stamped like the cut episode's last one
            # would read as a re-send of it (or restart the estimator's filters from it)
            self.episode_offset_ns = self.now_ns() + self.tick_ns * self.ticks_per_publish
        self._episode_started = True
        self.sim.reset(self.pose)
        self.control_step = 0
        with self._lock:
            self._targets.clear()
            self._latest_target = None
        header = Header(frame_id="episode")
        header.stamp = ros_io.to_time(self.now_ns())
        self.pub_episode.publish(header)
        self._period_samples = []
        self._period_raw = self.read_sample()
        self.publish_samples()
        self.publish_sample(self._period_raw)

    def advance_control_period(self, target: np.ndarray) -> None:
        """Lockstep: one control period of physics, its sensor samples read at the publish rate."""
        self.sim.set_target(target)
        started = time.monotonic()
        for _ in range(self.config.ticks_per_control // self.ticks_per_publish):
            self.sim.advance(self.ticks_per_publish)
            self._period_raw = self.read_sample()
        simulated = time.monotonic()
        self.publish_samples()
        self.publish_sample(self._period_raw)
        self.physics_s += simulated - started
        self.publish_s += time.monotonic() - simulated
        self.control_step += 1

    def episode_over(self) -> bool:
        return self.duration > 0 and self.sim.time >= self.duration - 1e-9

    # ------------------------------------------------------------------ loops
    def wait_for_graph(self) -> None:
        """Hold the first sample until `wait_for_subscribers` nodes take the sample batches and a policy is up (and
        the recorder and live saliency node, when asked to wait for them)."""
        if self.wait_for_subscribers <= 0:
            return
        deadline = time.monotonic() + self.wait_timeout
        while rclpy.ok() and time.monotonic() < deadline:
            # what the estimator reads is the batch (once it has one, it closes its per-topic inputs)
            ready = (
                self.pub_samples.get_subscription_count() >= self.wait_for_subscribers
                and self.count_publishers(ros_io.TOPICS["joint_targets"]) > 0
            )
            if ready and self.wait_for_recorder:  # by name: a `ros2 topic echo` matched first is not the recorder
                ready = not ros_io.peers_not_taking(
                    self, self.pub_gt_feet, ros_io.TOPICS["ground_truth_feet"], [self.recorder]
                ) and all(  # the policy node waits for its own outputs' matches; here the graph says enough
                    self.recorder in ros_io.subscriber_names(self, ros_io.TOPICS[topic])
                    for topic in ("joint_targets", "policy_step")
                )
            # a live saliency node loads torch and the policy: slower to start than a short lockstep run lasts
            if ready and self.wait_for_saliency:
                ready = self.saliency in ros_io.subscriber_names(
                    self, ros_io.TOPICS["policy_step"]
                ) and self.saliency in ros_io.publisher_names(self, ros_io.TOPICS["saliency"])
            if ready:
                time.sleep(0.5)  # what this node sees matched, the other peers match moments later
                return
            time.sleep(0.05)
        peers = [self.recorder] * self.wait_for_recorder + [self.saliency] * self.wait_for_saliency
        named = f" (waited for {', '.join(peers)}: recorder_node and saliency_node name them)" if peers else ""
        self.get_logger().warning(f"started without the expected subscribers after {self.wait_timeout:g} s{named}")

    def run_lockstep(self) -> None:
        self.wait_for_graph()
        self.run_started = time.monotonic()
        self.start_episode()
        while rclpy.ok() and not self.episode_over():
            waiting_since = time.monotonic()
            with self._lock:
                deadline = time.monotonic() + self.resend_period
                while self.control_step not in self._targets and not self._reset_requested:
                    if not self._lock.wait(timeout=max(deadline - time.monotonic(), 0.0)):
                        if not rclpy.ok():
                            return
                        self.resend()  # a lost sample must not stall the graph
                        self.resends += 1
                        deadline = time.monotonic() + self.resend_period
                if self._reset_requested:
                    self._reset_requested = False
                    target = None
                else:
                    target = self._targets.pop(self.control_step)
                    for old in [k for k in self._targets if k < self.control_step]:
                        del self._targets[old]
            self.wait_s += time.monotonic() - waiting_since
            if target is None:
                self.start_episode()
            else:
                self.advance_control_period(target)
        self.finished.set()

    def timing_summary(self) -> str:
        """Where lockstep wall time went: this node's physics and publishing, and the graph's answer."""
        steps = max(self.control_step, 1)
        return (
            f"per control step: physics {self.physics_s / steps * 1e3:.2f} ms, publishing "
            f"{self.publish_s / steps * 1e3:.2f} ms, waiting for the targets {self.wait_s / steps * 1e3:.2f} ms; "
            f"{self.resends} samples re-sent after {self.resend_period:g} s without an answer"
        )

    def run_realtime(self) -> None:
        self.wait_for_graph()
        self.run_started = time.monotonic()
        self.start_episode()
        period = self.ticks_per_publish / self.config.physics_rate_hz
        start = time.monotonic()
        published = 0
        while rclpy.ok() and not self.episode_over():
            with self._lock:
                if self._reset_requested:
                    self._reset_requested = False
                    reset = True
                else:
                    reset = False
                    if self._latest_target is not None:
                        self.sim.set_target(self._latest_target)
            if reset:
                self.start_episode()
                start, published = time.monotonic(), 0
                continue
            self.sim.advance(self.ticks_per_publish)
            raw = self.read_sample()  # realtime: every sample on its own, as it happens
            self.publish_samples()
            self.publish_sample(raw)
            published += 1
            delay = start + published * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        self.finished.set()


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = ros_io.create_or_exit(SimNode.NAME, SimNode)
    executor = ros_io.make_executor()
    executor.add_node(node)

    def spin() -> None:
        with contextlib.suppress(ExternalShutdownException):
            executor.spin()

    ros_io.freeze_startup_objects()
    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    try:
        (node.run_lockstep if node.mode == "lockstep" else node.run_realtime)()
        wall = time.monotonic() - node.run_started
        node.get_logger().info(
            f"finished after {node.sim.time:.2f} s of simulated time in {wall:.2f} s "
            f"({node.sim.time / wall:.2f}x real time)"
        )
        if node.mode == "lockstep":
            node.get_logger().info(node.timing_summary())
        time.sleep(0.5)  # let the last samples (and the answers to them) reach their subscribers
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()  # wakes the spinning executor
        executor.shutdown(timeout_sec=2.0)
        spinner.join(timeout=2.0)
        node.sim.close()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
