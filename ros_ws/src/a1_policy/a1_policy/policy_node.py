"""`policy_node`: feedback states of the policy's layout in, joint targets and policy steps out.

Subscribes to /a1/feedback_states (a1_msgs/FeedbackStates: every state of a sample in one message)
and takes from it the states its checkpoint was trained on (and the phase if it uses one), so it
answers after one delivery, not ten. With every input of control step k in, it runs the network once
and publishes the targets for step k.

Nothing unsafe leaves this node. It holds the last safe command (and logs the reason once) when:
an input is malformed or missing, has the wrong number of values, or holds a
non-finite or implausible value (states.PLAUSIBLE_RANGE); the inputs of a step are older, by their
stamps against the node's clock, than `stale_periods` control periods (so after a stall no command
is made from old inputs); no good input has arrived for that long (a timer restarted by every good
step, so the hold starts at the limit, not a period later); or the network's targets are not finite
and inside the joint limits. It resumes when good, fresh inputs return.

A hold answers the refused step (so a lockstep simulator goes on; a hold with no step of its own, such as
the watchdog's, answers the step after the last one seen). Before the episode's first good command there is
no last command: the hold then commands the joint angles measured at its onset (the feedback's fresh
joint_position, whatever the policy's layout), once the estimator and recorder checks have passed, and
nothing while no plausible measurement has come.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from typing import cast

import numpy as np
import rclpy
from a1_core import convention as cv
from a1_core.checkpoint import CheckpointError
from a1_core.controller import PolicyController
from a1_core.estimator import settings_mismatch
from a1_core.observation import ObservationBuilder
from a1_core.states import PHASE, implausible
from a1_msgs.msg import FeedbackStates, JointTargets, PolicyStep
from a1_ros import ros_io
from a1_ros.wire import FeedbackSample, PolicyOutputEncoders, decode_feedback_states
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.time import Time
from std_msgs.msg import String

from a1_policy.node_parameters import POLICY_PARAMETERS, RECORDER_WAIT_S

JOINT_POSITION = "joint_position"  # the measured pose a hold commands before the first good command
PENDING_STEPS = 10  # incomplete control steps kept while their other inputs may still come
PARAMETERS = POLICY_PARAMETERS


class LayoutMismatchError(ValueError):
    pass


class PolicyNode(Node):
    NAME = ros_io.NODE_NAMES["policy"]

    def __init__(self, subscribe_feedback: bool = True) -> None:
        """`subscribe_feedback=False`: the feedback states come from an estimator in this process
        (`EstimatorNode.connect_local(node.on_sample, node.local_inputs)`), not from DDS subscriptions."""
        super().__init__(self.NAME)
        params = ros_io.declare_and_read(self, PARAMETERS)
        requested = params["feedback_states"]
        if not params["policy"]:
            raise CheckpointError(
                "parameter 'policy' is empty: set it to a policy folder (e.g. policies/seeded/trot_full)"
            )
        self.controller = PolicyController.load(params["policy"])
        self.policy_path = params["policy"]
        layout = self.controller.layout
        requested = [s for s in requested if s]
        if requested and sorted(requested) != sorted(layout.states):
            raise LayoutMismatchError(
                f"feedback_states {requested} do not match the checkpoint's layout {list(layout.states)}; "
                "set feedback_states to the checkpoint's list or leave it empty"
            )
        self.layout = layout
        self.inputs = [*layout.states, *([PHASE] if layout.phase else [])]
        # what a composed estimator hands over: the inputs, and the measured pose for a hold before any command
        self.local_inputs = [*self.inputs, *([] if JOINT_POSITION in self.inputs else [JOINT_POSITION])]
        rate = self.controller.metadata.estimator.control_rate_hz
        self.period = 1.0 / rate
        self.stale_limit = params["stale_periods"] * self.period
        self.builder = ObservationBuilder(layout)
        self._pending: dict[int, dict[str, FeedbackSample]] = {}
        # the serialised targets of the last step answered, by (step, stamp): a re-sent sample has both the same
        self._answered: dict[tuple[int, int], bytes] = {}
        self._last_step: int | None = None  # of the last good step
        self._last_seen_step: int | None = None  # of the last input decoded, good or refused
        self._last_input_time: Time | None = None
        self._last_good_ns: int | None = None  # node-clock time of the last good step
        self._last_targets: np.ndarray | None = None
        self._measured_pose: np.ndarray | None = None  # the latest plausible joint_position seen
        self._hold_pose: np.ndarray | None = None  # latched at a hold's onset before the first good command
        self.holding = False
        self._pose_hold_logged = False
        self.pub_targets = self.create_publisher(JointTargets, ros_io.TOPICS["joint_targets"], ros_io.COMMAND_QOS)
        self.pub_step = self.create_publisher(PolicyStep, ros_io.TOPICS["policy_step"], ros_io.STREAM_QOS)
        # policy steps are volatile: whatever is published before the recorder's subscription matches this
        # publisher is not in the bag, and a graph-wide count says nothing about this publisher's own matches
        # readers of the policy steps to wait for, by name (a `ros2 topic echo` adds to the counts): the recorder
        # (which also takes the targets, beside the simulator) and the saliency node
        self._target_readers = 2 if params["wait_for_recorder"] else 1
        self._step_peers = [
            ros_io.full_node_name(self, params[name])
            for name, wanted in (("recorder_node", "wait_for_recorder"), ("saliency_node", "wait_for_saliency"))
            if params[wanted]
        ]
        self._target_peers = self._step_peers[:1] if params["wait_for_recorder"] else []
        self._recorder_deadline = time.monotonic() + RECORDER_WAIT_S if self._step_peers else None
        self.input_topic = self.resolve_topic_name(ros_io.TOPICS["feedback_states"])  # as logged: namespace included
        if subscribe_feedback:  # raw bytes, decoded without Python messages
            self.create_subscription(
                FeedbackStates,
                self.input_topic,
                cast(Callable[[bytes], None], self.on_states),
                ros_io.STATE_QOS,
                raw=True,
            )
        # the checkpoint owns how its inputs are made: act only once the estimator's latched settings agree
        self.check_estimator = bool(params["check_estimator"]) and subscribe_feedback
        self._estimator_checked = not self.check_estimator
        self._deferred: tuple[int, dict[str, FeedbackSample]] | None = None
        if self.check_estimator:
            self.create_subscription(
                String, ros_io.TOPICS["estimator_config"], self._on_estimator_config, ros_io.LATCHED_QOS
            )
        self.create_timer(self.period, self._watchdog)
        # fires `stale_limit` after the last good step (each good step restarts it): the hold's onset
        self._stale_timer = self.create_timer(self.stale_limit, self._on_no_good_step)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.labels = [e.label for e in layout.entries]
        self.sizes = [e.stop - e.start for e in layout.entries]
        self.encoders = PolicyOutputEncoders(self.labels, self.sizes)
        self.get_logger().info(
            f"policy {params['policy']} ({self.controller.metadata.task}), inputs {self.inputs}, "
            f"observation size {layout.size}"
        )

    # ------------------------------------------------------------------ inputs
    def on_states(self, data: bytes) -> None:
        """One serialised FeedbackStates: the inputs of one control step, taken or refused as one (states this
        policy does not take are ignored)."""
        try:
            samples = decode_feedback_states(data)
        except ValueError as err:
            self._hold(f"malformed message on {self.input_topic}: {err}")
            return
        some = next(iter(samples.values()), None)
        if some is not None:
            self._last_seen_step = some.step
        if JOINT_POSITION in samples:
            self._note_pose(samples[JOINT_POSITION])
        missing = [name for name in self.inputs if name not in samples]
        if missing:
            self._hold(
                f"{self.input_topic} carries no {', '.join(missing)} (it has {', '.join(samples) or 'nothing'})",
                some.step if some is not None else None,
            )
            return
        first = samples[self.inputs[0]]
        step, answered = first.step, self._answered.get((first.step, first.stamp_ns))
        if answered is not None:
            self.pub_targets.publish(answered)  # a re-sent sample: answer again, identically
            return
        self._take_step(step, {name: samples[name] for name in self.inputs}, self.input_topic)

    def on_sample(self, name: str, msg: FeedbackSample) -> None:
        """One feedback state of input `name` from an estimator in this process (composed); acts when step k's
        inputs are all in."""
        self._last_seen_step = msg.step
        if name == JOINT_POSITION:
            self._note_pose(msg)
            if name not in self.inputs:
                return
        step, answered = msg.step, self._answered.get((msg.step, msg.stamp_ns))
        if answered is not None and not self._pending.get(step):
            if name == self.inputs[0]:  # a re-sent sample comes as all of its states: answer it once
                self.pub_targets.publish(answered)
            return
        if msg.name != name:
            self._hold(f"the estimator in this process handed state '{msg.name}' as input {name}", step)
            return
        self._pending.setdefault(step, {})[name] = msg
        for old in [k for k in self._pending if k < step - PENDING_STEPS]:  # an input that never completes a step
            del self._pending[old]
        if len(self._pending[step]) == len(self.inputs):
            self._take_step(step, self._pending.pop(step), "the estimator in this process")
            for old in [k for k in self._pending if k < step]:
                del self._pending[old]

    def _take_step(self, step: int, msgs: dict[str, FeedbackSample], source: str) -> None:
        """All of step `step`'s inputs, checked together: one implausible state refuses the whole step."""
        for name, msg in msgs.items():
            problem = implausible(name, np.asarray(msg.values))
            if problem is not None:
                self._hold(f"{source} (step {step}): {name}: {problem}", step)
                return
        self._act(step, msgs)

    def _on_set_parameters(self, changes) -> SetParametersResult:
        """stale_periods may change while running (its descriptor refuses values out of range)."""
        for change in changes:
            if change.name == "stale_periods":
                self.stale_limit = float(change.value) * self.period
                self.destroy_timer(self._stale_timer)
                self._stale_timer = self.create_timer(self.stale_limit, self._on_no_good_step)
                self.get_logger().info(f"stale limit now {self.stale_limit:.3f} s")
        return SetParametersResult(successful=True)

    def _on_estimator_config(self, msg: String) -> None:
        """The estimator's settings: a contradiction of the checkpoint's is fatal (exit 2), agreement lets
        the policy act (on the step that waited for it, if any)."""
        try:
            running = json.loads(msg.data)
            problem = settings_mismatch(self.controller.metadata.estimator, running)
        except (ValueError, AttributeError) as err:
            problem = f"its settings message is unreadable ({err})"
        if problem is not None:
            self.get_logger().fatal(
                f"the estimator does not make the inputs policy {self.policy_path} was trained on: {problem}; "
                "configure the estimator from the policy (a1-stack and the launch file do)"
            )
            raise SystemExit(2)
        if not self._estimator_checked:
            self._estimator_checked = True
            self.get_logger().info("estimator settings match the policy's checkpoint")
        if self._deferred is not None:
            step, msgs = self._deferred
            self._deferred = None
            self._act(step, msgs)

    def _act(self, step: int, msgs: dict[str, FeedbackSample]) -> None:
        if not self._estimator_checked:
            if self._deferred is None:
                self.get_logger().info(
                    f"step {step} waits for the estimator's settings on {ros_io.TOPICS['estimator_config']} "
                    "(check_estimator:=false to run without the check)"
                )
            self._deferred = (step, msgs)  # answered once the estimator's settings are known to agree
            return
        if not self._recorder_listens():
            return  # unanswered: the lockstep simulator sends the sample again
        stamp_ns = min(m.stamp_ns for m in msgs.values())
        age = (self.get_clock().now().nanoseconds - stamp_ns) / 1e9
        if age > self.stale_limit:
            self._hold(f"inputs of step {step} are {age:.3f} s old (limit {self.stale_limit:.3f} s)", step)
            return
        states = {name: m.values for name, m in msgs.items()}
        if self._last_step is None or step <= self._last_step:
            if self._last_step is not None:
                self.get_logger().info(f"control step went from {self._last_step} to {step}: new episode")
            self.builder.reset(states)
            self._answered.clear()
        else:
            self.builder.push(states)
        obs = self.builder.observation(states.get(PHASE))
        out = self.controller.act(obs)
        if not safe_command(out.joint_targets):
            self._hold(f"the policy's targets for step {step} are not finite joint angles within the limits", step)
            return
        self._last_step = step
        stamp_ns = msgs[self.inputs[0]].stamp_ns
        self._stale_timer.reset()
        # the later of the node clock and the inputs' stamp: a /clock stream that lags the inputs (both
        # queued in one executor) must not make a fresh step look old when the clock catches up
        self._last_good_ns = max(self.get_clock().now().nanoseconds, min(m.stamp_ns for m in msgs.values()))
        self._last_input_time = Time(nanoseconds=stamp_ns, clock_type=self.get_clock().clock_type)
        if self._last_targets is None:
            self.get_logger().info(f"first observation at control step {step}: policy running")
        if self.holding:
            self.holding = False
            self.get_logger().info("inputs are back: policy resumed")
        targets = self.encoders.targets(stamp_ns, step, out.joint_targets)  # serialised JointTargets
        self.pub_targets.publish(targets)
        self._answered = {(step, stamp_ns): targets}
        self._last_targets = out.joint_targets
        self.pub_step.publish(
            self.encoders.policy_step(stamp_ns, step, obs, out.network_output, out.action, out.joint_targets)
        )

    def _recorder_listens(self) -> bool:
        """Whether a recorder has matched this node's policy steps and targets (the simulator takes the targets
        too), and the live saliency node its policy steps, as far as asked for; past the deadline the wait ends
        with a warning."""
        deadline = self._recorder_deadline
        if deadline is None:
            return True
        # an empty answer means every named peer matched; the targets' count also holds the simulator
        missing = ros_io.peers_not_taking(self, self.pub_step, ros_io.TOPICS["policy_step"], self._step_peers)
        for name in ros_io.peers_not_taking(self, self.pub_targets, ros_io.TOPICS["joint_targets"], self._target_peers):
            missing += [name] if name not in missing else []
        if not missing and self.pub_targets.get_subscription_count() >= self._target_readers:
            self._recorder_deadline = None
            return True
        if time.monotonic() > deadline:
            self.get_logger().warning(
                f"{', '.join(missing) or 'not every reader'} did not take this node's policy steps and targets in "
                f"{RECORDER_WAIT_S:g} s; running (recorder_node and saliency_node name the nodes waited for)"
            )
            self._recorder_deadline = None
            return True
        return False

    # ------------------------------------------------------------------ safety
    def _note_pose(self, msg: FeedbackSample) -> None:
        """Keep a measured joint pose that is plausible and fresh: what a hold commands before any good command."""
        values = np.asarray(msg.values, dtype=np.float64)
        age = (self.get_clock().now().nanoseconds - msg.stamp_ns) / 1e9
        if (
            msg.name == JOINT_POSITION
            and values.shape == (cv.NUM_JOINTS,)
            and implausible(JOINT_POSITION, values) is None
            and age <= self.stale_limit
        ):
            self._measured_pose = values

    def _hold(self, reason: str, step: int | None = None) -> None:
        """Command the episode's last good targets as the answer to `step`, the refused step (unknown: the one
        after the last step seen). Before the episode's first good command: the pose measured at the hold's onset,
        once the estimator's settings and the recorder's wait allow any answer."""
        if step == 0 and self._last_step:
            # a new episode's first step (the simulator put the robot back): the last episode's command means nothing
            # now. Only step 0 says so: a late sample of an old step refused as stale is no new episode
            self._last_targets = self._last_step = self._hold_pose = None
        targets = self._last_targets
        if targets is None:
            if self._hold_pose is None:  # (the encoder clamps every command to the joint limits)
                self._hold_pose = self._measured_pose
            targets = self._hold_pose
        if step is None and self._last_seen_step is not None:
            step = self._last_seen_step + 1
        if not self.holding:
            self.holding = True
            self._pose_hold_logged = False
            if targets is None:
                reason += (
                    "; no measured joint pose to hold yet, so nothing is sent until a plausible joint_position comes"
                )
            self.get_logger().warning(f"safe hold: {reason}")
        if targets is None or step is None:
            return
        if self._last_targets is None:
            if not (self._estimator_checked and self._recorder_listens()):
                return  # unanswered, as a good step would be: the lockstep simulator sends the sample again
            if not self._pose_hold_logged:
                self._pose_hold_logged = True
                self.get_logger().info(
                    f"no good command yet: holding the joint pose measured at the hold's onset (step {step})"
                )
        self.pub_targets.publish(
            self.encoders.targets(self.get_clock().now().nanoseconds, step, targets, safe_hold=True)
        )

    def _watchdog(self) -> None:
        if self._last_input_time is None:
            return
        age = (self.get_clock().now() - self._last_input_time).nanoseconds / 1e9
        if age > self.stale_limit:
            self._hold(f"inputs are {age:.3f} s old (limit {self.stale_limit:.3f} s)")

    def _on_no_good_step(self) -> None:
        """`stale_limit` has passed since the last good step (the timer restarts at each one). The node
        clock decides: a timer on simulated time can fire early when /clock jumps."""
        if self._last_good_ns is None:
            return
        quiet = (self.get_clock().now().nanoseconds - self._last_good_ns) / 1e9
        if quiet >= self.stale_limit:
            self._hold(f"no good input for {quiet:.3f} s (limit {self.stale_limit:.3f} s)")


def safe_command(targets: np.ndarray) -> bool:
    """The final guard on every published command: 12 finite angles inside the joint limits."""
    q = np.asarray(targets, dtype=np.float64)
    return bool(
        q.shape == (cv.NUM_JOINTS,)
        and np.all(np.isfinite(q))
        and np.all(q >= cv.JOINT_LOWER - 1e-9)
        and np.all(q <= cv.JOINT_UPPER + 1e-9)
    )


def main(args: list[str] | None = None) -> None:
    import torch

    # one small MLP forward per control step: extra intra-op threads only spin-wait and take the
    # cores the simulator and estimator need
    torch.set_num_threads(1)
    rclpy.init(args=args)
    ros_io.spin_until_shutdown(
        ros_io.create_or_exit(PolicyNode.NAME, PolicyNode, (CheckpointError, LayoutMismatchError))
    )


if __name__ == "__main__":
    main()
