"""The policy node never commands garbage: bad policy folders are refused at start, bad or stale inputs
hold the last safe command (logged once, no traceback), and every published command is finite and
inside the joint limits. Real processes, a real policy folder, a real DDS feeder."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.layouts import Layout
from a1_core.testing import wobbly_policy
from a1_ros.testing import Procs, node_cmd, rclpy_context, ros_env, wait_for
from safetensors.torch import load_file, save_file

pytestmark = pytest.mark.slow

GRAVITY_LAYOUT = Layout(("gravity_vector",), False)  # one input, no phase: simple to feed by hand


def _start_policy(procs: Procs, policy, *params: str):
    return procs.start("policy", node_cmd("a1_policy.policy_node", "-p", f"policy:={policy}", *params))


@pytest.mark.parametrize(
    ("corrupt", "expected"),
    [
        ("nan_weight", "tensor 'net.4.weight' holds 1 non-finite values"),
        ("nan_bound", "field 'action_bounds'"),
        ("hidden_string", "field 'network.hidden'"),
        ("huge_hidden", "field 'network.hidden'"),
        ("obs_dim", "field 'network.obs_dim'"),
    ],
)
def test_a_bad_policy_folder_is_one_error_line_and_exit_2(tmp_path, corrupt, expected):
    policy = wobbly_policy(tmp_path / "policy", GRAVITY_LAYOUT)
    meta_path = policy / "policy.json"
    meta = json.loads(meta_path.read_text())
    if corrupt == "nan_weight":
        tensors = load_file(str(policy / "policy.safetensors"))
        tensors["net.4.weight"][3, 1] = float("nan")
        save_file(tensors, str(policy / "policy.safetensors"))
    elif corrupt == "nan_bound":
        meta["action_bounds"]["upper"][4] = float("nan")
    elif corrupt == "hidden_string":
        meta["network"]["hidden"] = ["256", 256]
    elif corrupt == "huge_hidden":
        meta["network"]["hidden"] = [10**9, 256]  # would allocate 4 GB before noticing the weights differ
    elif corrupt == "obs_dim":
        meta["network"]["obs_dim"] = 7
    meta_path.write_text(json.dumps(meta))
    procs = Procs(ros_env(tmp_path), tmp_path / "logs")
    assert _start_policy(procs, policy).wait(timeout=60) == 2
    out = procs.log("policy")
    errors = [line for line in out.splitlines() if line.startswith("[FATAL]") and "[a1_policy]: " in line]
    assert len(errors) == 1 and expected in errors[0], out
    assert "Traceback" not in out


def _feeder(env: dict[str, str], received: list):
    """A node on the test's domain that publishes the feedback states by hand and collects the joint targets:
    (its context, to shut down, the node, its publisher, and `spin(seconds)` of its executor)."""
    import rclpy
    from a1_msgs.msg import FeedbackStates, JointTargets
    from a1_ros import ros_io
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy_context(env)
    node = rclpy.create_node("feeder", context=context)
    pub = node.create_publisher(FeedbackStates, "/a1/feedback_states", ros_io.STATE_QOS)
    node.create_subscription(JointTargets, "/a1/joint_targets", received.append, ros_io.COMMAND_QOS)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def spin(seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)

    return context, node, pub, spin


def test_bad_and_stale_inputs_hold_and_nothing_unsafe_is_published(tmp_path):
    import rclpy
    from a1_msgs.msg import FeedbackStates

    policy = wobbly_policy(tmp_path / "policy", GRAVITY_LAYOUT)
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    received: list = []
    good_steps: list[int] = []
    context, node, pub, spin = _feeder(env, received)
    try:
        # fed by hand (no estimator); a 1 s staleness limit, so that a loaded machine's delivery delays are not
        # taken for stale inputs
        proc = _start_policy(procs, policy, "-p", "check_estimator:=false", "-p", "stale_periods:=25.0")

        def discovered() -> bool:
            spin(0.05)
            return pub.get_subscription_count() > 0 and node.count_publishers("/a1/joint_targets") > 0

        assert wait_for(discovered, 60), procs.log("policy")
        step = 0

        def answered(done, seconds: float = 30.0) -> bool:
            end = time.monotonic() + seconds
            while not done() and time.monotonic() < end:
                spin(0.01)
            return done()

        def holds() -> int:
            return sum(m.safe_hold for m in received)

        def send(values, name: str = "gravity_vector", age: float = 0.0, good: bool = False, sizes=None) -> None:
            nonlocal step
            step += 1
            sizes = [len(values)] if sizes is None else sizes
            msg = FeedbackStates(step=step, names=[name], sizes=sizes, values=[float(v) for v in values])
            now = node.get_clock().now().nanoseconds - int(age * 1e9)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now, 10**9)
            pub.publish(msg)
            if good:  # feedback is latched at depth 1: the next sample waits for this one's answer, or it replaces it
                good_steps.append(step)
                sent = step
                assert answered(lambda: any(m.step == sent and not m.safe_hold for m in received)), procs.log("policy")

        def bad(fault) -> None:  # a fault is answered by a held command, which the next sample waits for
            before = holds()
            fault()
            assert answered(lambda: holds() > before), procs.log("policy")

        upright = [0.0, 0.0, -1.0]
        faults = [
            ("huge", lambda: send([1e30, 0.0, -1.0]), "outside the plausible range"),
            ("nan", lambda: send([float("nan"), 0.0, -1.0]), "non-finite values"),
            ("length", lambda: send([0.0, 0.0, -1.0, 0.0]), "4 values where gravity_vector has 3"),
            (
                "missing",
                lambda: send(upright, name="base_position"),
                "carries no gravity_vector (it has base_position)",
            ),
            ("sizes", lambda: send(upright, sizes=[2]), "the sizes add up to 2 values, the message carries 3"),
            ("bytes", lambda: pub.publish(b"\x00\x01\x00\x00\x05\x00"), "malformed message"),
            ("stale", lambda: send(upright, age=5.0), "s old (limit 1.000 s)"),
        ]
        # each sample waits for the node's answer before the next is sent, so none replaces another in the
        # depth-1 latched queue however slowly the node runs (the first one, latched, reaches it once it listens)
        for _ in range(6):
            send(upright, good=True)
        for _, fault, _ in faults:
            bad(fault)
            for _ in range(3):
                send(upright, good=True)
        spin(1.5)  # inputs stop: the watchdog holds
        assert proc.poll() is None, procs.log("policy")  # no fault killed the node
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
    log = procs.log("policy")
    assert "Traceback" not in log
    for name, _, reason in faults:
        assert reason in log, f"{name}: {reason!r} not logged\n{log}"
    assert log.count("safe hold") == len(faults) + 1, log  # each outage logged once, then the final stop
    assert log.count("policy resumed") == len(faults), log
    for msg in received:  # the final guard: nothing unsafe ever left the node
        q = np.asarray(msg.position)
        assert q.shape == (12,) and np.all(np.isfinite(q))
        assert np.all(q >= cv.JOINT_LOWER - 1e-9) and np.all(q <= cv.JOINT_UPPER + 1e-9)
    normal_steps = [m.step for m in received if not m.safe_hold]
    assert normal_steps == good_steps  # a command for every good step, never for a bad or stale one
    assert received[-1].safe_hold


def test_a_policy_fed_by_an_estimator_with_other_settings_stops_naming_both(tmp_path):
    """The checkpoint owns how its inputs are made: a policy trained on normalised contact forces and a 1 s gait
    refuses an estimator that makes sigmoid contacts and a 0.48 s phase (started by hand, not by a1-stack)."""
    from a1_core.estimator import EstimatorConfig

    trained = EstimatorConfig(contact_mode="normalized", gait_period=1.0)
    policy = wobbly_policy(tmp_path / "policy", GRAVITY_LAYOUT, estimator=trained)
    procs = Procs(ros_env(tmp_path), tmp_path / "logs")
    try:
        procs.start("estimator", node_cmd("a1_policy.estimator_node"))  # default settings
        proc = _start_policy(procs, policy)
        assert proc.wait(timeout=60) == 2
    finally:
        procs.stop_all()
    log = procs.log("policy")
    assert "contact_mode is 'sigmoid' where the policy was trained with 'normalized'" in log
    assert "gait_period is 0.48 where the policy was trained with 1.0" in log
    assert "Traceback" not in log


def test_with_a_recorder_expected_the_first_answer_waits_until_one_listens(tmp_path):
    """Lockstep recording: policy steps are volatile, so the node answers step 0 only once the recorder has matched
    its policy steps and targets (a graph-wide count would let the first steps out before the bag listens), and the
    recorder by its node name: a `ros2 topic echo` of both topics, matched first, once stood in for it."""
    import rclpy
    from a1_msgs.msg import FeedbackStates, JointTargets, PolicyStep
    from a1_ros import ros_io
    from rclpy.executors import SingleThreadedExecutor

    policy = wobbly_policy(tmp_path / "policy", GRAVITY_LAYOUT)
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    answers: list = []
    steps: list = []
    context, node, pub, spin = _feeder(env, answers)
    try:
        params = ("-p", "check_estimator:=false", "-p", "stale_periods:=1000.0", "-p", "wait_for_recorder:=true")
        _start_policy(procs, policy, *params)

        def send() -> None:  # step 0 again and again, as the lockstep simulator re-sends an unanswered sample
            msg = FeedbackStates(step=0, names=["gravity_vector"], sizes=[3], values=[0.0, 0.0, -1.0])
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(node.get_clock().now().nanoseconds, 10**9)
            pub.publish(msg)
            spin(0.2)

        assert wait_for(lambda: (spin(0.05), pub.get_subscription_count() > 0)[1], 60), procs.log("policy")
        for _ in range(15):  # 3 s: matched to the feeder, no recorder yet
            send()
        assert not answers, procs.log("policy")
        # an echo of both topics under another name: the counts are met, but it is not the recorder
        echo = rclpy.create_node("a1_echo", context=context)
        echo.create_subscription(PolicyStep, "/a1/policy_step", lambda m: None, ros_io.STREAM_QOS)
        echo.create_subscription(JointTargets, "/a1/joint_targets", lambda m: None, ros_io.COMMAND_QOS)
        for _ in range(15):
            send()
        assert not answers, "answered with only an echo listening:\n" + procs.log("policy")
        # the recorder comes: it takes the policy steps and the targets
        recorder = rclpy.create_node("a1_recorder", context=context)
        recorder.create_subscription(PolicyStep, "/a1/policy_step", steps.append, ros_io.STREAM_QOS)
        recorder.create_subscription(JointTargets, "/a1/joint_targets", lambda m: None, ros_io.COMMAND_QOS)
        deadline = time.monotonic() + 30
        while not answers and time.monotonic() < deadline:
            send()
        assert answers and answers[0].step == 0 and not answers[0].safe_hold, procs.log("policy")
        assert "did not take" not in procs.log("policy")  # answered for the recorder, not at the wait's deadline
        reader = SingleThreadedExecutor(context=context)
        reader.add_node(recorder)
        assert wait_for(lambda: (reader.spin_once(timeout_sec=0.05), steps)[1], 10)
        assert steps[0].step == 0  # the recorder has step 0
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)


def _pose_feeder(tmp_path):
    """A policy on gravity and joint angles, and `send(step, gravity, joints)` / `answer(step)` of a feeder."""
    from a1_msgs.msg import FeedbackStates

    policy = wobbly_policy(tmp_path / "policy", Layout(("gravity_vector", "joint_position"), False))
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    received: list = []
    context, node, pub, spin = _feeder(env, received)
    _start_policy(procs, policy, "-p", "check_estimator:=false", "-p", "stale_periods:=1000.0")
    assert wait_for(lambda: (spin(0.05), pub.get_subscription_count() > 0)[1], 60), procs.log("policy")

    def send(step: int, gravity, joints, age: float = 0.0) -> None:
        names, sizes, values = ["gravity_vector"], [3], list(gravity)
        if joints is not None:
            names, sizes, values = [*names, "joint_position"], [3, 12], [*values, *joints]
        msg = FeedbackStates(step=step, names=names, sizes=sizes, values=[float(v) for v in values])
        stamp = node.get_clock().now().nanoseconds - int(age * 1e9)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
        pub.publish(msg)

    def answer(step: int, seconds: float = 30.0):
        """The first command received for `step` after this call (None if none came)."""
        seen = len(received)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            spin(0.01)
            for m in received[seen:]:
                if m.step == step:
                    return m
        return None

    return procs, context, send, answer, received


POSE = np.array([0.05, 0.7, 1.4, -0.05, 0.8, 1.5, 0.1, 0.9, 1.6, -0.1, 1.0, 1.7])  # canonical: knees positive
UPRIGHT, NAN_GRAVITY = [0.0, 0.0, -1.0], [float("nan"), 0.0, -1.0]


def test_a_hold_answers_the_refused_step_and_before_a_good_command_keeps_the_measured_pose(tmp_path):
    """A hold answers the step it refuses, so a lockstep simulator goes on. Before any good command of an episode
    there is no last command to hold: the hold commands the joint angles measured at its onset (the message's
    joint_position), and a later fault repeats that pose; a new episode's refused first step gets its own measured
    pose, not the last episode's command, while a late sample of an old step is no new episode."""
    import rclpy

    procs, context, send, answer, _ = _pose_feeder(tmp_path)
    try:
        send(0, NAN_GRAVITY, POSE)
        first = answer(0)
        assert first is not None and first.safe_hold, procs.log("policy")
        np.testing.assert_allclose(first.position, POSE, atol=1e-12)
        send(1, NAN_GRAVITY, POSE + 0.2)  # the robot sagged: the hold still commands the pose of its onset
        second = answer(1)
        assert second is not None and second.safe_hold, procs.log("policy")
        np.testing.assert_allclose(second.position, POSE, atol=1e-12)
        send(2, UPRIGHT, POSE)
        good = answer(2)
        assert good is not None and not good.safe_hold, procs.log("policy")
        for step in (3, 4):  # refused after a good command: each answered, by the last good command
            send(step, NAN_GRAVITY, POSE)
            held = answer(step)
            assert held is not None and held.safe_hold, procs.log("policy")
            np.testing.assert_allclose(held.position, good.position, atol=1e-12)
        send(5, UPRIGHT, POSE)
        last = answer(5)
        assert last is not None, procs.log("policy")
        send(3, UPRIGHT, POSE - 0.1, age=100.0)  # a late sample of an old step, refused as stale: no new episode
        late = answer(3)
        assert late is not None and late.safe_hold, procs.log("policy")
        np.testing.assert_allclose(late.position, last.position, atol=1e-12)
        send(6, UPRIGHT, POSE)
        assert answer(6) is not None, procs.log("policy")
        restart = POSE - 0.1
        send(0, NAN_GRAVITY, restart)  # the simulator reset: a new episode whose first step is refused
        new_episode = answer(0)
        assert new_episode is not None and new_episode.safe_hold, procs.log("policy")
        np.testing.assert_allclose(new_episode.position, restart, atol=1e-12)
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
    assert procs.log("policy").count("no good command yet: holding the joint pose measured") == 2


def test_a_hold_with_no_measured_pose_commands_nothing_until_one_comes(tmp_path):
    import rclpy

    procs, context, send, answer, received = _pose_feeder(tmp_path)
    try:
        send(0, UPRIGHT, [float("nan")] + [0.0] * 11)  # the joint angles themselves are refused
        assert answer(0, seconds=3.0) is None, procs.log("policy")
        assert "no measured joint pose to hold yet" in procs.log("policy")
        send(1, NAN_GRAVITY, POSE)  # a plausible measurement comes: the hold commands it
        held = answer(1)
        assert held is not None and held.safe_hold, procs.log("policy")
        np.testing.assert_allclose(held.position, POSE, atol=1e-12)
        assert [m.step for m in received] == [1], procs.log("policy")
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
