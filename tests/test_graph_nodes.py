"""Integration tests on real node processes (private ROS domain, each process stopped by PID)."""

import signal
import time
from collections import Counter

import numpy as np
import pytest
from a1_bag.bagfile import deserialize, read_messages
from a1_core.layouts import Layout
from a1_core.states import STATE_NAMES
from graph_helpers import (
    LOCKSTEP_CONFIG,
    Procs,
    node_cmd,
    rclpy_context,
    recorder_cmd,
    ros_env,
    stack_run,
    wait_for,
    wobbly_policy,
)

pytestmark = pytest.mark.slow


def _graph_run(tmp_path):
    """What a graph test starts from: a small policy, the test's ROS environment, its processes and a bag path."""
    env = ros_env(tmp_path)
    return wobbly_policy(tmp_path / "policy"), env, Procs(env, tmp_path / "logs"), tmp_path / "bag"


def test_topics_and_rates_in_lockstep(tmp_path):
    """At 500 Hz sensors and a 25 Hz policy, 1 s of sim time holds 501 sensor samples, all of them in the
    /a1/sensor_samples batches (one per control period), and 26 control steps; the sensor topics, odometry
    and ground truth carry the control instants' samples."""
    policy = wobbly_policy(tmp_path / "policy")
    bag = tmp_path / "bag"
    result = stack_run(
        ros_env(tmp_path),
        str(LOCKSTEP_CONFIG),
        "--policy",
        str(policy),
        "--duration",
        "1",
        "--record",
        str(bag),
        "--log-dir",
        str(tmp_path / "logs"),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    messages, report = read_messages(bag)
    assert report.finalised and not report.warnings
    # lockstep may re-send a sample (and the answers to it) while it waits: count distinct stamps
    stamps: dict[str, set] = {}
    sample_stamps: set[int] = set()
    for m in messages:
        msg = deserialize(m)
        if not hasattr(msg, "header") and m.topic != "/clock":  # unstamped (descriptions) or stamped per transform
            continue
        stamp = msg.clock if m.topic == "/clock" else msg.header.stamp
        stamps.setdefault(m.topic, set()).add((stamp.sec, stamp.nanosec))
        if m.topic == "/a1/sensor_samples":
            assert len(msg.joint_position) == 12 * len(msg.stamp_ns)
            sample_stamps.update(int(ns) for ns in msg.stamp_ns)
    counts = {topic: len(s) for topic, s in stamps.items()}
    assert sorted(sample_stamps) == [i * 2_000_000 for i in range(501)]
    assert counts["/a1/sensor_samples"] == 26
    for topic in ("/a1/joint_states", "/a1/imu", "/a1/foot_contacts", "/clock", "/a1/odom", "/a1/ground_truth/odom"):
        assert counts[topic] == 26, topic
    assert counts["/a1/ground_truth/feet"] == 26
    for name in (*STATE_NAMES, "phase"):  # the recorded policy's layout is every state and the phase
        assert counts[f"/a1/feedback/{name}"] == 26, name
    assert counts["/a1/policy_step"] == 26 and counts["/a1/joint_targets"] == 26
    # re-sends are rare once the policy answers; the episode's first sample may be re-sent while it starts up
    per_stamp = Counter(
        (msg.header.stamp.sec, msg.header.stamp.nanosec)
        for msg in (deserialize(m) for m in messages if m.topic == "/a1/joint_states")
    )
    first = min(per_stamp)
    assert sum(n - 1 for stamp, n in per_stamp.items() if stamp != first) <= 5, per_stamp.most_common(3)
    types = {m.topic: m.type for m in messages}
    assert types["/a1/joint_states"] == "sensor_msgs/msg/JointState"
    assert types["/a1/imu"] == "sensor_msgs/msg/Imu"
    assert types["/a1/ground_truth/odom"] == "nav_msgs/msg/Odometry"
    assert types["/a1/sensor_samples"] == "a1_msgs/msg/SensorSamples"
    assert types["/clock"] == "rosgraph_msgs/msg/Clock"
    stamps_js = sorted({deserialize(m).header.stamp.nanosec for m in messages if m.topic == "/a1/joint_states"})[:3]
    assert stamps_js == [0, 40_000_000, 80_000_000]
    joint_state = deserialize(next(m for m in messages if m.topic == "/a1/joint_states"))
    assert list(joint_state.name)[:3] == ["FL_hip_joint", "FL_upper_joint", "FL_lower_joint"]  # the URDF's names


def test_layout_mismatch_is_a_clear_startup_error(tmp_path):
    policy = wobbly_policy(tmp_path / "policy", Layout.named("trot", phase=True))
    procs = Procs(ros_env(tmp_path), tmp_path / "logs")
    proc = procs.start(
        "policy",
        node_cmd(
            "a1_policy.policy_node", "-p", f"policy:={policy}", "-p", "feedback_states:=[joint_position,gravity_vector]"
        ),
    )
    assert proc.wait(timeout=60) == 2
    out = procs.log("policy")
    assert "feedback_states ['joint_position', 'gravity_vector']" in out
    assert "['joint_position', 'gravity_vector', 'base_linear_velocity']" in out
    assert "Traceback" not in out


def test_missing_policy_folder_is_a_clear_error(tmp_path):
    procs = Procs(ros_env(tmp_path), tmp_path / "logs")
    proc = procs.start("policy", node_cmd("a1_policy.policy_node", "-p", f"policy:={tmp_path / 'nope'}"))
    assert proc.wait(timeout=60) == 2
    assert "is not a policy folder" in procs.log("policy")


def test_watchdog_holds_when_the_estimator_stops(tmp_path):
    policy, env, procs, bag = _graph_run(tmp_path)
    try:
        recorder = procs.start(
            "recorder",
            recorder_cmd(bag, ["/a1/joint_targets", "/a1/policy_step", "/clock"]),
        )
        estimator = procs.start("estimator", node_cmd("a1_policy.estimator_node", "-p", "use_sim_time:=true"))
        # the first command waits for the recorder to match (CI once recorded none of the commands before the
        # kill); the recorder takes the policy steps, which the policy counts too
        policy_args = ("-p", f"policy:={policy}", "-p", "use_sim_time:=true", "-p", "wait_for_recorder:=true")
        procs.start("policy", node_cmd("a1_policy.policy_node", *policy_args))
        procs.start(
            "sim",
            node_cmd(
                "a1_sim.sim_node",
                "-p",
                "mode:=realtime",
                "-p",
                "publish_rate_hz:=100.0",
                "-p",
                "wait_for_subscribers:=1",
            ),
        )
        assert wait_for(lambda: "policy running" in procs.log("policy"), 60), procs.log("policy")
        time.sleep(1.0)
        before_kill = len(procs.log("policy"))
        procs.stop(estimator, signal.SIGKILL)
        assert wait_for(lambda: "safe hold" in procs.log("policy")[before_kill:], 20), procs.log("policy")
        time.sleep(0.5)
        procs.stop(recorder)
    finally:
        procs.stop_all()
    after_kill = procs.log("policy")[before_kill:]
    # an overloaded machine can add short outages around the kill; the last one never ends and is logged once
    final_outage = after_kill[after_kill.rfind("resumed") + 1 :] if "resumed" in after_kill else after_kill
    assert final_outage.count("safe hold") == 1
    # samples at 100 Hz for a policy that filters at 500 Hz: each step from 5 of its 20 samples, said in the log
    assert "of 20 samples" in procs.log("estimator") and "publish_rate_hz must be 500" in procs.log("estimator")
    messages, _ = read_messages(bag, {"/a1/joint_targets"})
    targets = [deserialize(m) for m in messages]
    normal = [t for t in targets if not t.safe_hold]
    held = [t for t in targets if t.safe_hold]
    assert len(normal) > 10 and len(held) >= 3, (len(normal), len(held), procs.log("recorder"), procs.log("policy"))
    np.testing.assert_allclose(held[-1].position, normal[-1].position)  # holds the last command


def test_a_reader_that_is_not_the_recorder_does_not_start_a_recorded_run(tmp_path):
    """The waits for a recorder once counted subscribers: a `ros2 topic echo`, or a second recorder under another
    name, matched first and stood in for it, so the lockstep run started and the bag missed its first steps. They
    match the recorder by its node name (`recorder_node`)."""
    import rclpy
    from a1_msgs.msg import PolicyStep
    from a1_ros import ros_io

    policy, env, procs, bag = _graph_run(tmp_path)
    context = rclpy_context(env)
    recorder = None
    try:
        node = rclpy.create_node("a1_echo", context=context)  # a reader of the policy steps, as `ros2 topic echo`
        seen: list[int] = []
        node.create_subscription(PolicyStep, "/a1/policy_step", lambda m: seen.append(int(m.step)), ros_io.STREAM_QOS)
        # a second recorder under another name takes every recorded topic, as the stack's recorder would
        procs.start("decoy", recorder_cmd(tmp_path / "decoy_bag", node_name="a1_decoy_recorder"))
        waits = ("-p", "use_sim_time:=true", "-p", "wait_for_recorder:=true")
        procs.start("estimator", node_cmd("a1_policy.estimator_node", *waits))
        procs.start("policy", node_cmd("a1_policy.policy_node", "-p", f"policy:={policy}", *waits))
        sim_args = ("mode:=lockstep", "duration:=1.0", "wait_for_subscribers:=1", "wait_for_recorder:=true")
        sim = procs.start(
            "sim", node_cmd("a1_sim.sim_node", *[w for a in sim_args for w in ("-p", a)], "-p", "wait_timeout:=120.0")
        )
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)

        def spun(predicate) -> bool:
            executor.spin_once(timeout_sec=0.05)
            return bool(predicate())

        # the graph is up: the policy offers its steps, the simulator its samples, the decoy takes the commands
        up = lambda: (  # noqa: E731
            node.count_publishers("/a1/policy_step")
            and node.count_publishers("/a1/sensor_samples")
            and node.count_subscribers("/a1/joint_targets") >= 2
        )
        ran = lambda: seen or sim.poll() is not None  # noqa: E731
        assert wait_for(lambda: spun(lambda: up() or ran()), 60, period=0.0), procs.log("policy") + procs.log("sim")
        assert not wait_for(lambda: spun(ran), 5.0, period=0.0), "ran without the recorder:\n" + procs.log("sim")
        recorder = procs.start("recorder", recorder_cmd(bag))
        assert sim.wait(timeout=120) == 0, procs.log("sim")
        assert wait_for(lambda: spun(lambda: seen and seen[-1] == 25), 20, period=0.0), seen[-3:]
        spun(lambda: time.sleep(0.5))  # what the echo has, the recorder's queue may still hold
        procs.stop(recorder)
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
    messages, _ = read_messages(bag, {"/a1/policy_step"})
    steps = sorted({deserialize(m).step for m in messages})
    assert steps == list(range(26)), (steps[:3], len(steps), procs.log("recorder")[-1500:])


def test_recorder_survives_sigkill_and_finalises_on_sigint(tmp_path):
    policy = wobbly_policy(tmp_path / "policy")
    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    try:
        rec_kill = procs.start("rec_kill", recorder_cmd(killed))
        rec_clean = procs.start("rec_clean", recorder_cmd(clean))
        procs.start("estimator", node_cmd("a1_policy.estimator_node", "-p", "use_sim_time:=true"))
        procs.start("policy", node_cmd("a1_policy.policy_node", "-p", f"policy:={policy}", "-p", "use_sim_time:=true"))
        procs.start(
            "sim",
            node_cmd(
                "a1_sim.sim_node",
                "-p",
                "mode:=realtime",
                "-p",
                "publish_rate_hz:=100.0",
                "-p",
                "wait_for_subscribers:=3",
            ),
        )
        assert wait_for(lambda: "policy running" in procs.log("policy"), 60), procs.log("policy")
        time.sleep(3.0)
        killed_ns = time.time_ns()  # the recorders stamp what they receive with the system clock
        procs.stop(rec_kill, signal.SIGKILL)
        time.sleep(1.0)
        assert procs.stop(rec_clean, signal.SIGINT) == 0
    finally:
        procs.stop_all()
    clean_msgs, clean_report = read_messages(clean)
    assert clean_report.finalised and not clean_report.warnings
    killed_msgs, killed_report = read_messages(killed)
    assert not killed_report.finalised and killed_report.warnings
    # the killed bag lost at most about a second: it holds what the clean bag received until 1.2 s before the
    # kill (by the messages' own log times: a rate averaged over the bag undercounts the stream, which starts
    # after the latched messages of the start-up)
    assert killed_msgs[-1].log_time_ns >= killed_ns - 1.2e9
    before_kill = sum(m.log_time_ns <= killed_ns - 1.2e9 for m in clean_msgs)
    assert before_kill > 1000 and len(killed_msgs) >= before_kill
    decoded = [deserialize(m) for m in killed_msgs if m.topic == "/a1/joint_states"]
    assert len(decoded) > 100 and len(decoded[-1].position) == 12


def test_player_round_trip(tmp_path):
    policy = wobbly_policy(tmp_path / "policy")
    env = ros_env(tmp_path)
    original = tmp_path / "original"
    result = stack_run(
        env,
        str(LOCKSTEP_CONFIG),
        "--policy",
        str(policy),
        "--duration",
        "2",
        "--record",
        str(original),
        "--log-dir",
        str(tmp_path / "logs"),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    procs = Procs(env, tmp_path / "logs2")
    replayed = tmp_path / "replayed"
    try:
        recorder = procs.start("recorder", recorder_cmd(replayed))
        time.sleep(2.0)
        player = procs.start(
            "player",
            [*node_cmd("a1_bag_transport.player_node")[:4], str(original), "--rate", "2", "--wait-subscribers", "2"],
        )
        assert player.wait(timeout=60) == 0, procs.log("player")
        time.sleep(1.0)
        procs.stop(recorder)
    finally:
        procs.stop_all()
    a, _ = read_messages(original)
    b, _ = read_messages(replayed)
    by_topic_a, by_topic_b = {}, {}
    for m in a:
        by_topic_a.setdefault(m.topic, []).append(bytes(m.data))
    for m in b:
        by_topic_b.setdefault(m.topic, []).append(bytes(m.data))
    assert set(by_topic_a) == set(by_topic_b)
    for topic, datas in by_topic_a.items():
        assert by_topic_b[topic] == datas, topic


def test_reset_service_starts_a_new_episode(tmp_path):
    """A reset asked for mid-episode restarts the episode, and the new one runs its full length.

    The request is sent when this test has seen the policy reach step 25 of a 500-step episode, so it lands
    mid-episode however fast the machine runs the lockstep graph (a fixed sleep did not on an idle machine).
    """
    import rclpy
    from a1_core.messages import stamp_ns
    from a1_msgs.msg import PolicyStep
    from a1_ros import ros_io
    from std_srvs.srv import Trigger

    episode_steps = 500  # 20 s at 25 Hz
    policy, env, procs, bag = _graph_run(tmp_path)
    context = rclpy_context(env)
    try:
        recorder = procs.start(
            "recorder",
            recorder_cmd(bag, ["/a1/policy_step", "/a1/sim/episode_start", "/a1/joint_targets", "/a1/sensor_samples"]),
        )
        procs.start("estimator", node_cmd("a1_policy.estimator_node", "-p", "use_sim_time:=true"))
        # the policy answers step 0 once the recorder has matched its outputs (a recorder that matched late had
        # missed the first episode and the new one's first steps, so the bag showed no restart)
        policy_args = ("-p", f"policy:={policy}", "-p", "use_sim_time:=true", "-p", "wait_for_recorder:=true")
        procs.start("policy", node_cmd("a1_policy.policy_node", *policy_args))
        node = rclpy.create_node("reset_client", context=context)
        seen_steps: list[int] = []
        node.create_subscription(
            PolicyStep, "/a1/policy_step", lambda m: seen_steps.append(int(m.step)), ros_io.SENSOR_QOS
        )
        client = node.create_client(Trigger, "/a1_sim/reset")
        sim = procs.start(
            "sim",
            node_cmd(
                "a1_sim.sim_node",
                "-p",
                "mode:=lockstep",
                "-p",
                f"duration:={episode_steps / 25.0}",
                "-p",
                "wait_for_subscribers:=2",
                # and its first samples wait for the recorder too: the raw topics rebuild the episodes below (on
                # a loaded machine the recorder once matched the sim's samples 6 steps late, and the rebuilt first
                # episode lacked them)
                "-p",
                "wait_for_recorder:=true",
            ),
        )
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        assert client.wait_for_service(timeout_sec=30)  # discovered before the episode starts
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (seen_steps and seen_steps[-1] >= 25):
            executor.spin_once(timeout_sec=0.05)
        assert seen_steps and seen_steps[-1] >= 25, procs.log("policy")
        asked_at = seen_steps[-1]
        future = client.call_async(Trigger.Request())
        executor.spin_until_future_complete(future, timeout_sec=20)
        assert future.result() is not None and future.result().success, (future.result(), procs.log("sim")[-2000:])
        assert sim.wait(timeout=120) == 0, procs.log("sim")
        time.sleep(0.5)
        procs.stop(recorder)
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
    messages, _ = read_messages(bag)
    steps = [deserialize(m).step for m in messages if m.topic == "/a1/policy_step"]
    episodes = [m for m in messages if m.topic == "/a1/sim/episode_start"]
    restarts = [i for i in range(1, len(steps)) if steps[i] < steps[i - 1]]
    detail = f"asked at step {asked_at}; steps {steps[:3]}..{steps[-3:]}, restarts {restarts}, {len(episodes)} starts"
    assert len(episodes) >= 2, detail + "\n" + procs.log("sim")[-2000:]
    assert len(restarts) == 1 and steps[restarts[0]] == 0, detail
    assert asked_at <= steps[restarts[0] - 1] < episode_steps, detail  # the reset cut the first episode short
    assert steps[-1] == episode_steps, detail  # the new episode ran its full length
    assert "new episode" in procs.log("policy")
    # the new episode's first sample comes after the last one of the episode it cut short: with the same stamp, the
    # estimator took it for a re-send, or restarted its filters from the old episode's last sample
    stamps = [stamp_ns(deserialize(m).header) for m in messages if m.topic == "/a1/policy_step"]
    assert stamps[restarts[0]] > stamps[restarts[0] - 1], (detail, stamps[restarts[0] - 3 : restarts[0] + 3])
    _assert_rebuilt_episode_by_episode(bag, policy, tmp_path / "raw_only")


def _assert_rebuilt_episode_by_episode(bag, policy, raw_only) -> None:
    """A bag without /a1/policy_step is rebuilt from the sample batches one episode at a time: each episode's
    filters start from its own first sample, so every rebuilt input equals the one the policy was given."""
    from a1_bag.bagfile import BagWriter
    from a1_core.checkpoint import load_policy
    from a1_saliency.bagdata import load_episodes

    messages, _ = read_messages(bag)
    writer = BagWriter(raw_only)
    for m in messages:
        if m.topic != "/a1/policy_step":
            writer.add_topic(m.topic, m.type)
            writer.write(m.topic, m.data, m.log_time_ns)
    writer.close()
    _, metadata = load_policy(policy)
    exact = load_episodes(bag, metadata, warn=lambda _: None)
    rebuilt = load_episodes(raw_only, metadata, warn=lambda _: None)
    assert [e.source for e in rebuilt] == ["rebuilt from raw topics"] * 2
    assert len(rebuilt) == len(exact) == 2
    for made, given in zip(rebuilt, exact, strict=True):
        row = {int(ns): i for i, ns in enumerate(made.stamps_ns)}
        common = [i for i, ns in enumerate(given.stamps_ns) if int(ns) in row]
        assert len(common) >= len(given.stamps_ns) - 1, (len(common), len(given.stamps_ns))
        np.testing.assert_allclose(
            made.observations[[row[int(given.stamps_ns[i])] for i in common]], given.observations[common], atol=1e-9
        )


def test_estimator_holds_odometry_from_a_slower_unsynchronised_source(tmp_path):
    """A driver's joints, IMU and contacts at 100 Hz, odometry at 25 Hz stamped 1 ms off their cycle:
    the estimator still samples at 25 Hz, with the latest odometry."""
    import rclpy
    from a1_core.sensors import RawSensors
    from a1_msgs.msg import FeedbackState
    from a1_ros import ros_io

    env = ros_env(tmp_path)
    procs = Procs(env, tmp_path / "logs")
    context = rclpy_context(env)
    received: list[FeedbackState] = []
    try:
        procs.start("estimator", node_cmd("a1_policy.estimator_node"))
        node = rclpy.create_node("fake_driver", context=context)
        pubs = {
            k: node.create_publisher(t, ros_io.TOPICS[k], ros_io.SENSOR_QOS)
            for k, t in (
                ("joint_states", ros_io.JointState),
                ("imu", ros_io.Imu),
                ("foot_contacts", ros_io.FootContacts),
                ("odom", ros_io.Odometry),
            )
        }
        topic = ros_io.feedback_topic("base_linear_velocity")
        node.create_subscription(FeedbackState, topic, received.append, ros_io.PER_STATE_QOS)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)

        # every input matched and the output too, so no early sample is lost to discovery on a busy machine
        def matched() -> bool:
            return all(p.get_subscription_count() > 0 for p in pubs.values()) and node.count_publishers(topic) > 0

        assert wait_for(matched, 30), procs.log("estimator")
        raw = RawSensors(
            stamp=0.0,
            joint_position=np.tile([0.0, -0.785, 1.57], 4),
            joint_velocity=np.zeros(12),
            joint_torque=np.zeros(12),
            imu_orientation=np.array([0.0, 0.0, 0.0, 1.0]),
            imu_angular_velocity=np.zeros(3),
            imu_linear_acceleration=np.array([0.0, 0.0, 9.81]),
            foot_forces=np.tile([0.0, 0.0, 30.0], (4, 1)),
            base_position=np.array([0.0, 0.0, 0.3]),
            base_linear_velocity=np.array([0.3, 0.0, 0.0]),
        )
        contact = np.ones(4)
        for k in range(150):  # 1.5 s of driver time at 100 Hz, sent at about real time
            ns = 1_000_000_000 + k * 10_000_000
            if k % 4 == 0:  # 25 Hz odometry, 1 ms older than the cycle it arrives with
                pubs["odom"].publish(
                    ros_io.odometry_msg(
                        ns - 1_000_000, raw.base_position, raw.imu_orientation, raw.base_linear_velocity, np.zeros(3)
                    )
                )
            pubs["joint_states"].publish(ros_io.joint_state_msg(ns, raw))
            pubs["imu"].publish(ros_io.imu_msg(ns, raw))
            pubs["foot_contacts"].publish(ros_io.foot_contacts_msg(ns, raw, contact))
            executor.spin_once(timeout_sec=0.01)
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        procs.stop_all()
        rclpy.try_shutdown(context=context)
    assert len(received) >= 30, procs.log("estimator")  # 1.5 s at 25 Hz is 37; best effort may lose a few
    steps = [m.step for m in received]
    assert steps == sorted(steps)
    assert received[-1].values[0] == pytest.approx(0.3, abs=0.02)  # filtered forward velocity, base frame


def test_the_stack_waits_for_a_recorder_started_by_hand_under_the_name_given(tmp_path):
    """Recording the stack with `ros2 bag record` (node `rosbag2_recorder`) needed `recorder_node:=...` and
    `wait_for_recorder:=true` set on each node by hand; `a1-stack run --recorder-node NAME` sets them on every node
    and starts no recorder of its own. Here a recorder under another name stands in for `ros2 bag record`."""
    import sys

    policy, env, procs, bag = _graph_run(tmp_path)
    try:
        stack = procs.start(
            "stack",
            [sys.executable, "-m", "a1_bringup.stack", "run", str(LOCKSTEP_CONFIG), "--policy", str(policy)]
            + ["--duration", "1", "--recorder-node", "hand_recorder", "--log-dir", str(tmp_path / "stack_logs")],
        )
        assert not wait_for(lambda: stack.poll() is not None, 15.0), "ran without the recorder:\n" + procs.log("stack")
        recorder = procs.start("recorder", recorder_cmd(bag, node_name="hand_recorder"))
        assert stack.wait(timeout=120) == 0, procs.log("stack")
        procs.stop(recorder)
    finally:
        procs.stop_all()
    steps = sorted({deserialize(m).step for m in read_messages(bag, {"/a1/policy_step"})[0]})
    assert steps == list(range(26)), (steps[:3], len(steps), procs.log("recorder")[-1500:])


def _refusal(tmp_path, *args: str) -> str:
    """The one line a1-stack refuses these arguments with (exit code 2, before any node starts)."""
    policy = str(wobbly_policy(tmp_path / "policy"))
    result = stack_run(ros_env(tmp_path), str(LOCKSTEP_CONFIG), "--policy", policy, *args, timeout=60)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    return lines[0]


def test_the_stack_refuses_its_own_recorder_and_one_started_by_hand_together(tmp_path):
    line = _refusal(tmp_path, "--record", str(tmp_path / "bag"), "--recorder-node", "rosbag2_recorder")
    assert "--record" in line and "--recorder-node" in line and not (tmp_path / "bag").exists()


def test_the_stack_refuses_a_recorder_node_name_ros_would_refuse(tmp_path):
    assert "is not a ROS node name" in _refusal(tmp_path, "--recorder-node", "9-recorder")
