"""`saliency_node`: live saliency, the per-state importance of every step the policy takes.

It subscribes to the policy node's `a1/policy_step` (the exact observation each command came from) and
publishes `a1/saliency` (a1_msgs/StateImportance) for it: the same integrated gradients the offline tool
computes (`a1_saliency.attribution.actor_saliency_g`, 25 path points, zero baseline, float64), grouped by
state, so a plotting panel charts which feedback the policy leans on as it moves, and the numbers equal
`a1-saliency analyze`'s per-step G on the recorded bag. A node of its own beside the policy node, so the
command path never waits for it (and the deployment package needs no saliency code).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import rclpy
from a1_core.checkpoint import CheckpointError
from a1_core.states import PHASE
from a1_msgs.msg import PolicyStep, StateImportance
from a1_ros import ros_io
from a1_saliency import saliency as sal
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from a1_policy.node_parameters import RECORDER_WAIT_S, SALIENCY_PARAMETERS

PARAMETERS = SALIENCY_PARAMETERS
DRAIN_IDLE_S = 0.5  # on a stop, the queue counts as worked off once no step came for this long
DRAIN_LIMIT_S = 4.0  # working off and acknowledgement together, from the stop


def step_importance(actor: Any, observation: np.ndarray, groups: sal.Groups, steps: int) -> tuple:
    """(importance, share) per state of `groups.names` for one observation: mean |IG| over each state's columns,
    and those normalised over the feedback states (the phase excluded)."""
    import torch
    from a1_saliency.attribution import actor_saliency_g

    g = actor_saliency_g(actor, torch.as_tensor(observation, dtype=torch.float64)[None], steps)[0].numpy()
    importance = np.array([g[groups.columns[n]].mean() for n in groups.names])
    feedback = np.array([n != PHASE for n in groups.names])
    total = importance[feedback].sum()
    share = np.where(feedback, importance / total if total > 0 else 0.0, 0.0)
    return importance, share


class SaliencyNode(Node):
    NAME = ros_io.NODE_NAMES["saliency"]

    def __init__(self) -> None:
        super().__init__(self.NAME)
        params = ros_io.declare_and_read(self, PARAMETERS)
        if not params["policy"]:
            raise CheckpointError("parameter 'policy' is empty: set it to the policy folder the policy node runs")
        import torch
        from a1_core.controller import PolicyController

        self.controller = PolicyController.load(params["policy"])
        self.actor = self.controller.actor.to(torch.float64)
        self.steps = int(params["steps"])
        # the policy's own layout groups the columns; a step whose recorded layout differs is not this policy's
        entries = self.controller.layout.entries
        self.groups = sal.Groups.from_entries(list(entries))
        self.layout = ([e.label for e in entries], [e.stop - e.start for e in entries])
        self.steps_taken = 0  # policy steps received, published or skipped: how a stop knows the queue is empty
        self.published = 0
        self.pub = self.create_publisher(StateImportance, ros_io.TOPICS["saliency"], ros_io.STREAM_QOS)
        self.get_logger().info(f"live saliency of {params['policy']} on {ros_io.TOPICS['saliency']}")
        self._recorder_deadline = time.monotonic() + RECORDER_WAIT_S
        self._recorder = ros_io.full_node_name(self, params["recorder_node"])  # by name: an echo is not the recorder
        if params["wait_for_recorder"]:  # importance is volatile: what is sent before a recorder matched is lost
            # wall time: on sim time it would wait for a clock that only moves once the policy (waiting here) runs
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self._waiting = self.create_timer(0.05, self._subscribe_once_recorded, clock=steady)
        else:
            self._subscribe()

    def _subscribe(self) -> None:
        self.create_subscription(PolicyStep, ros_io.TOPICS["policy_step"], self._on_step, ros_io.STREAM_QOS)

    def _subscribe_once_recorded(self) -> None:
        late = time.monotonic() > self._recorder_deadline
        recorded = not ros_io.peers_not_taking(self, self.pub, ros_io.TOPICS["saliency"], [self._recorder])
        if not recorded and not late:
            return
        if late and not recorded:
            self.get_logger().warning(
                f"{self._recorder} did not take {ros_io.TOPICS['saliency']} in {RECORDER_WAIT_S:g} s "
                "(recorder_node names the recorder waited for)"
            )
        self.destroy_timer(self._waiting)
        self._subscribe()

    def _on_step(self, msg: PolicyStep) -> None:
        self.steps_taken += 1
        if msg.safe_hold:
            return
        if (list(msg.layout_names), [int(n) for n in msg.layout_sizes]) != self.layout:
            self.get_logger().warning(
                f"step {msg.step}: its inputs {list(msg.layout_names)} are not this policy's {self.layout[0]} "
                "(another policy on the topic?); skipped",
                throttle_duration_sec=5.0,
            )
            return
        observation = np.asarray(msg.observation, dtype=np.float64)
        if observation.shape != (self.controller.layout.size,) or not np.all(np.isfinite(observation)):
            self.get_logger().warning(f"step {msg.step}: an observation this policy cannot take; skipped")
            return
        importance, share = step_importance(self.actor, observation, self.groups, self.steps)
        out = StateImportance(step=msg.step, names=list(self.groups.names))
        out.header = msg.header
        out.importance, out.share = importance.tolist(), share.tolist()
        self.pub.publish(out)
        self.published += 1


def spin_then_drain(node: SaliencyNode, idle_s: float = DRAIN_IDLE_S, limit_s: float = DRAIN_LIMIT_S) -> None:
    """Spin until SIGINT or SIGTERM, then finish: the steps already received are worked off (until none has come
    for `idle_s`) and their importance acknowledged by the subscribers (a recorder), all within `limit_s` (inside
    `ros2 launch`'s 5 s before it escalates); a second signal ends it at once. The node lags the policy (its
    first gradient is slow), so a stop on the policy's last step had dropped every step still queued: a one-second
    run recorded no importance at all."""
    import signal

    from rclpy.duration import Duration
    from rclpy.executors import ExternalShutdownException

    stopping: list[int] = []

    def on_signal(signum, frame):
        if stopping:  # a second stop: no more draining
            raise KeyboardInterrupt
        stopping.append(signum)

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    executor = ros_io.make_executor(node.context)
    executor.add_node(node)
    ros_io.freeze_startup_objects()
    try:
        while rclpy.ok() and not stopping:
            executor.spin_once(timeout_sec=0.1)
        deadline = time.monotonic() + limit_s
        seen, last_step_at = node.steps_taken, time.monotonic()
        while rclpy.ok() and time.monotonic() - last_step_at < idle_s and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            if node.steps_taken != seen:
                seen, last_step_at = node.steps_taken, time.monotonic()
        left = max(deadline - time.monotonic(), 0.0)
        acked = node.pub.wait_for_all_acked(Duration(seconds=left))
        node.get_logger().info(
            f"stopped after {node.steps_taken} policy steps, {node.published} published"
            + ("" if acked else f", not all acknowledged within {limit_s:g} s of the stop")
        )
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def main(args: list[str] | None = None) -> None:
    import torch
    from rclpy.signals import SignalHandlerOptions

    torch.set_num_threads(1)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)  # a stop drains first (spin_then_drain)
    spin_then_drain(ros_io.create_or_exit(SaliencyNode.NAME, SaliencyNode, (CheckpointError,)))


if __name__ == "__main__":
    main()
