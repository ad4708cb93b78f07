"""Node-graph speed: lockstep real-time factor, realtime latency and control-period jitter."""

from __future__ import annotations

import contextlib
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, cast

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "ros_ws/src/a1_bringup/config"
SPLIT = r"physics ([0-9.]+) ms, publishing ([0-9.]+) ms, waiting for the targets ([0-9.]+) ms"  # the sim's summary
RESENDS = r"; ([0-9]+) samples re-sent"


def _policy() -> Path:
    for name in ("seeded/trot_full", "stand_full"):
        if (ROOT / "policies" / name / "policy.json").exists():
            return ROOT / "policies" / name
    raise SystemExit("bench: no policy in policies/")


def _policy_filtering_at(rate_hz: float, tmp: Path) -> Path:
    """The shipped policy with its state filters set to `rate_hz` (the checkpoint owns the rate): 25 Hz is
    the filter once per control step, 500 Hz every sensor sample. The same network either way."""
    source = _policy()
    folder = tmp / f"policy_{rate_hz:g}hz"
    shutil.copytree(source, folder)
    meta = json.loads((folder / "policy.json").read_text())
    meta["estimator"].pop("rate_hz", None)
    meta["estimator"]["filter_rate_hz"] = float(rate_hz)
    (folder / "policy.json").write_text(json.dumps(meta, indent=1))
    return folder


def _env(tmp: Path) -> dict[str, str]:
    env = dict(os.environ)
    env.update(
        ROS_DOMAIN_ID=str(random.randint(101, 200)),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        ROS_HOME=str(tmp / "ros"),
        ROS_LOG_DIR=str(tmp / "ros_log"),
    )
    return env


def _stack_command(tmp: Path, config: Path, *extra: str, filter_rate: float = 500.0) -> list[str]:
    """`a1-stack run` of `config` with the benchmark policy filtering at `filter_rate`, its logs under `tmp`."""
    policy = str(_policy_filtering_at(filter_rate, tmp))
    launcher = [sys.executable, "-m", "a1_bringup.stack", "run", str(config)]
    return [*launcher, "--policy", policy, "--log-dir", str(tmp / "logs"), *extra]


def _stack(tmp: Path, config: Path, *extra: str, env: dict[str, str] | None = None, filter_rate: float = 500.0) -> str:
    cmd = _stack_command(tmp, config, *extra, filter_rate=filter_rate)
    subprocess.run(cmd, env=env or _env(tmp), capture_output=True, text=True, timeout=600, check=True)
    return (tmp / "logs" / "a1_sim.log").read_text()


def _lockstep_trial(filter_rate: int, executor: str, compose: bool) -> dict:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        env = _env(tmp)
        env["A1_EXECUTOR"] = executor
        extra = ["--compose"] if compose else []
        config = CONFIG / "stack_lockstep.yaml"
        log = _stack(
            tmp, config, "--duration", "10", "--record", str(tmp / "bag"), *extra, env=env, filter_rate=filter_rate
        )
    match = re.search(r"in ([0-9.]+) s \(([0-9.]+)x real time\)", log)
    split = re.search(SPLIT, log)
    if match is None or split is None:
        raise SystemExit(f"bench: the simulator's log holds no timing summary:\n{log[-2000:]}")
    names = ("physics", "publishing", "graph_answer")
    resends = re.search(RESENDS, log)
    return {
        "resends": int(resends.group(1)) if resends else None,
        "wall_s": float(match.group(1)),
        "rtf": float(match.group(2)),
        "per_step_ms": dict(zip(names, map(float, split.groups()), strict=True)),
    }


EVENTS_EPISODE_S = 10.0  # simulated seconds of the EventsExecutor trial's episode, as lockstep_rtf's
EVENTS_STOP_WAIT_S = 30.0  # how long the launcher gets after SIGINT before it is killed


def events_executor_trial(limit_s: float = 90.0) -> dict:
    """One separate-process lockstep trial with every node on rclpy.experimental.EventsExecutor
    (A1_EXECUTOR=events; the launcher's monitor stays on LeanExecutor), as `lockstep_rtf`'s others: whether the
    episode ends within `limit_s` of wall time, and if not, what the simulator's log says. The launcher is then
    stopped with SIGINT (and killed after EVENTS_STOP_WAIT_S), and any node that outlives it is killed."""
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        env = _env(tmp)
        env["A1_EXECUTOR"] = "events"
        extra = ("--duration", f"{EVENTS_EPISODE_S:g}", "--record", str(tmp / "bag"))
        cmd = _stack_command(tmp, CONFIG / "stack_lockstep.yaml", *extra)
        launcher = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            code = launcher.wait(timeout=limit_s)
            finished = True
        except subprocess.TimeoutExpired:
            launcher.send_signal(signal.SIGINT)
            try:
                code = launcher.wait(timeout=EVENTS_STOP_WAIT_S)
            except subprocess.TimeoutExpired:
                launcher.kill()
                code = launcher.wait()
            finished = False
        left = _kill_processes_naming(str(tmp))  # nodes that outlived their launcher (each has its own session)
        log_path = tmp / "logs" / "a1_sim.log"
        log = log_path.read_text(errors="replace") if log_path.exists() else ""
    match = re.search(r"in ([0-9.]+) s \(([0-9.]+)x real time\)", log)
    resends = re.search(RESENDS, log)
    return {
        "executor": "events",
        "limit_s": limit_s,
        "episode_s": EVENTS_EPISODE_S,
        "stop_wait_s": EVENTS_STOP_WAIT_S,
        "episode_finished": bool(finished and match),
        "rtf": float(match.group(2)) if match else None,
        "launcher_exit": code,
        "resends": int(resends.group(1)) if resends else None,
        "sim_log_tail": log.strip().splitlines()[-3:],
        "nodes_left_running": left,
    }


def _kill_processes_naming(text: str) -> list[str]:
    """SIGKILL every process whose command line holds `text` (a trial's temporary folder); their commands."""
    killed = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            command = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in command:
            with contextlib.suppress(ProcessLookupError):
                os.kill(int(proc.name), signal.SIGKILL)
                killed.append(command.strip())
    return killed


def lockstep_rtf(repeats: int = 3) -> dict:
    """Full graph (sim + estimator + policy + recorder), 10 s episode, sensors sampled at 500 Hz and sent once
    per control period as /a1/sensor_samples. The policy's filters at 500 Hz (every sample; the default) as
    separate processes and composed (--compose), on rclpy's SingleThreadedExecutor (the baseline of the
    executor ratio), and at 25 Hz (once per control step, how policies before the sensor-rate filter were
    trained). Each the median of `repeats` runs (a trial has run at well under half the others' speed on this
    machine, hence the median)."""
    out: dict = {"goal_rtf": 5.0}
    runs = (
        ("filter_500hz", 500, "lean", False),
        ("filter_500hz_composed", 500, "lean", True),
        ("filter_500hz_rclpy_executor", 500, "rclpy", False),
        ("filter_25hz", 25, "lean", False),
    )
    for key, rate, executor, compose in runs:
        trials = [_lockstep_trial(rate, executor, compose) for _ in range(repeats)]
        middle = sorted(trials, key=lambda t: t["rtf"])[len(trials) // 2]
        out[key] = {
            **middle,
            "filter_rate_hz": rate,
            "executor": executor,
            "composed": compose,
            "rtf_trials": [t["rtf"] for t in trials],
        }
    out["lean_vs_rclpy_executor"] = round(out["filter_500hz"]["rtf"] / out["filter_500hz_rclpy_executor"]["rtf"], 2)
    out["filter_500hz_vs_25hz"] = round(out["filter_500hz"]["rtf"] / out["filter_25hz"]["rtf"], 2)
    return out


def realtime_latency(duration: float = 10.0) -> dict:
    """Sensor publication to the joint targets that answer it (median, p99), and control-period jitter:
    the graph as separate processes, and with the estimator and the policy node composed in one."""
    out: dict[str, Any] = {
        "separate": _realtime_probe(duration, compose=False),
        "composed": _realtime_probe(duration, compose=True),
    }
    # live saliency (a node of its own, fed by the policy steps): what it does to the command path, and its cost
    out["composed_with_live_saliency"] = _realtime_probe(duration, compose=True, live_saliency=True)
    out["live_saliency_ms_per_step"] = _live_saliency_cost()
    out["goal"] = {"latency_median_ms": 2.0, "latency_p99_ms": 10.0, "jitter_p99_ms": 2.0}
    out["note"] = (
        "latency: from the simulator's first DDS write of a sample (/a1/sensor_samples or /a1/joint_states, "
        "whichever it writes first; source timestamp) to the answering "
        "/a1/joint_targets reaching a probe node's reader (reception timestamp), both stamped by the middleware; "
        "jitter: between successive answers' reception timestamps; from 1 s after the first answer; a missed "
        "answer shows as a 40 ms period error. callback_latency_ms: the same interval between the probe's Python "
        "callbacks (the measure before session 12), which a probe scheduled late under load shortens"
    )
    return out


def _live_saliency_cost(steps: int = 200) -> dict:
    """The saliency node's work per policy step (saliency_node.step_importance: 25-point integrated gradients
    in float64 on the benchmark policy), in-process on one thread: median and p99 over `steps` observations."""
    import torch
    from a1_core.controller import PolicyController
    from a1_policy.saliency_node import step_importance
    from a1_saliency import saliency as sal

    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as d:
        controller = PolicyController.load(_policy_filtering_at(500.0, Path(d)))
    actor = controller.actor.to(torch.float64)
    groups = sal.Groups.from_entries(list(controller.metadata.layout.entries))
    rng = np.random.default_rng(0)
    times = []
    for _ in range(steps):
        observation = rng.normal(size=controller.metadata.layout.size)
        started = time.perf_counter()
        step_importance(actor, observation, groups, 25)
        times.append((time.perf_counter() - started) * 1e3)
    return {"median": round(float(np.median(times)), 3), "p99": round(float(np.percentile(times, 99)), 3)}


def _realtime_probe(duration: float, compose: bool, live_saliency: bool = False) -> dict:
    import rclpy
    from a1_msgs.msg import JointTargets, SensorSamples
    from a1_ros import ros_io
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        env = _env(tmp)
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]  # as the stack's
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=int(env["ROS_DOMAIN_ID"]))
        node = rclpy.create_node("a1_bench_probe", context=context)
        # DDS timestamps, taken by the middleware as the simulator writes a sample and as the answer reaches
        # this node's reader: a probe that Python schedules late cannot shorten or stretch them (callback
        # times did, down to an impossible 0.02 ms under load); the callback times are kept for comparison
        sensor_at: dict[int, tuple[int, float]] = {}
        answers: list[tuple[int, int, float]] = []

        joint_reader: list = []

        def on_sensor(data, info):  # raw: the probe must not load the machine it measures
            stamp, written, now = ros_io.header_stamp_ns(data), info["source_timestamp"], time.perf_counter()
            first = sensor_at.get(stamp, (written, now))
            sensor_at[stamp] = (min(first[0], written), min(first[1], now))  # the sample's first write, first arrival

        def on_batch(data, info):
            on_sensor(data, info)
            if joint_reader:  # a simulator that writes the batches: stop reading (and so making it write) joint states
                node.destroy_subscription(joint_reader.pop())

        def on_target(data, info):
            if not deserialize_message(data, JointTargets).safe_hold:
                answers.append((ros_io.header_stamp_ns(data), info["received_timestamp"], time.perf_counter()))

        # (data, info) callbacks: rclpy passes the message info to a callback that takes two arguments
        # the batch is what the estimator reads (written first since session 13; a one-sample batch's stamp is
        # the sample's); joint states for simulators that write only the sensor topics in realtime
        node.create_subscription(
            SensorSamples, ros_io.TOPICS["sensor_samples"], cast(Any, on_batch), ros_io.SAMPLES_QOS, raw=True
        )
        joint_reader.append(
            node.create_subscription(
                JointState, ros_io.TOPICS["joint_states"], cast(Any, on_sensor), ros_io.SENSOR_INPUT_QOS, raw=True
            )
        )
        node.create_subscription(
            JointTargets, ros_io.TOPICS["joint_targets"], cast(Any, on_target), ros_io.COMMAND_QOS, raw=True
        )
        executor = ros_io.make_executor(context)
        executor.add_node(node)
        spinner = threading.Thread(target=executor.spin, daemon=True)
        spinner.start()
        try:
            extra = (["--compose"] if compose else []) + (["--live-saliency"] if live_saliency else [])
            _stack(tmp, CONFIG / "stack_realtime.yaml", "--duration", str(duration), *extra, env=env)
        finally:
            rclpy.try_shutdown(context=context)
            executor.shutdown(timeout_sec=2.0)
            spinner.join(timeout=2.0)
    matched = sorted((s, received, t) for s, received, t in answers if s in sensor_at)
    if len(matched) < 2:
        raise SystemExit(
            f"bench: the probe saw {len(sensor_at)} sensor samples and {len(answers)} answers, too few matched"
        )
    # steady state: from 1 s after the first answer (the policy joins a free-running simulator, as on a robot)
    start = matched[0][0] + 10**9
    steady = [row for row in matched if row[0] >= start]
    stamps = np.array([s for s, _, _ in steady])
    latency = np.array([(received - sensor_at[s][0]) / 1e6 for s, received, _ in steady])
    callback_latency = np.array([(t - sensor_at[s][1]) * 1e3 for s, _, t in steady])
    periods = np.diff(np.array([received for _, received, _ in steady])) / 1e6
    jitter = np.abs(periods - 40.0)
    expected = int(round((stamps[-1] - stamps[0]) / 40e6)) + 1
    return {
        "answers": len(matched),
        "steady_state_answers": len(steady),
        "steady_state_missed": expected - len(steady),
        "latency_ms": _median_p99(latency),
        "period_jitter_ms": _median_p99(jitter),
        "callback_latency_ms": _median_p99(callback_latency),
    }


def _median_p99(values: np.ndarray) -> dict:
    return {"median": round(float(np.median(values)), 3), "p99": round(float(np.percentile(values, 99)), 3)}


def _lazy_pubs(node) -> list:
    """The sim node's publishers that write only while subscribed: sensors, ground truth, /tf."""
    names = ("joints", "imu", "contacts", "clock", "odom", "gt_odom", "gt_feet", "tf")
    return [getattr(node, f"pub_{name}") for name in names]


def _subscribe_all(node) -> list:
    """Raw, never-spun readers on the sensor batch (first) and every sensor and ground-truth topic, matched."""
    from a1_ros import ros_io

    pubs = [node.pub_samples, *_lazy_pubs(node)]
    readers = [
        node.create_subscription(pub.msg_type, pub.topic_name, lambda _: None, ros_io.SAMPLES_QOS, raw=True)
        if pub is node.pub_samples
        else node.create_subscription(pub.msg_type, pub.topic_name, lambda _: None, ros_io.SENSOR_INPUT_QOS, raw=True)
        for pub in pubs
    ]
    _wait_matched(pubs)
    return readers


def _wait_matched(pubs: list, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while any(pub.get_subscription_count() == 0 for pub in pubs):
        if time.monotonic() > deadline:
            raise SystemExit("bench: the sim node's topics did not match their readers in 10 s")
        time.sleep(0.01)


def _wait_unmatched(pubs: list, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while any(pub.get_subscription_count() for pub in pubs):
        if time.monotonic() > deadline:
            raise SystemExit("bench: the sim node's topics kept their readers 10 s after they were destroyed")
        time.sleep(0.01)


def sim_sample_cost(samples: int = 2000) -> dict:
    """The sim node's cost per 2 ms sample in realtime mode: physics, then physics + publishing from the CDR
    codec (a1_ros.wire) with truth at the control rate and a reader on every topic, against building every
    message in Python; and the node's cost when only the sample batches are read (the graph without a recorder)."""
    import rclpy
    from a1_ros import ros_io
    from a1_sim.sim_node import SimNode
    from rosgraph_msgs.msg import Clock

    with tempfile.TemporaryDirectory() as d:
        os.environ.update(_env(Path(d)))
        rclpy.init()
        try:
            node = SimNode()
            node.sim.reset(node.pose)
            node.ticks_per_truth = node.config.ticks_per_control  # as stack_realtime.yaml sets it

            def built_messages() -> None:  # every topic built as a Python message, each sample (no batch, no /tf)
                ns = node.now_ns()
                raw = node.sim.read_sensors()
                truth = node.sim.ground_truth()
                node.pub_clock.publish(Clock(clock=ros_io.to_time(ns)))
                node.pub_joints.publish(ros_io.joint_state_msg(ns, raw))
                node.pub_imu.publish(ros_io.imu_msg(ns, raw))
                node.pub_contacts.publish(ros_io.foot_contacts_msg(ns, raw, node.contact(raw.foot_forces)))
                for pub, pos, orn, lin in (
                    (node.pub_odom, raw.base_position, raw.imu_orientation, raw.base_linear_velocity),
                    (node.pub_gt_odom, truth.base_position, truth.base_orientation, truth.base_linear_velocity),
                ):
                    pub.publish(ros_io.odometry_msg(ns, pos, orn, lin, truth.base_angular_velocity))
                node.pub_gt_feet.publish(ros_io.ground_truth_feet_msg(ns, truth))

            timings = {}

            def encoded() -> None:  # a sample read and published as the realtime simulator node does
                raw = node.read_sample()
                node.publish_samples()
                node.publish_sample(raw)

            # a reader on every topic (a recorder's graph), then on the sample batches only (what the estimator
            # reads): the node writes a topic only while it has a subscriber
            readers = _subscribe_all(node)
            for name, publish in (("physics", None), ("codec", encoded), ("built", built_messages)):
                start = time.perf_counter()
                for _ in range(samples):
                    node.sim.advance(node.ticks_per_publish)
                    if publish is not None:
                        publish()
                timings[name] = (time.perf_counter() - start) / samples * 1e3
            for reader in readers[1:]:
                node.destroy_subscription(reader)
            _wait_unmatched(_lazy_pubs(node))
            start = time.perf_counter()
            for _ in range(samples):
                node.sim.advance(node.ticks_per_publish)
                encoded()
            timings["batch_only"] = (time.perf_counter() - start) / samples * 1e3
            node.destroy_node()
        finally:
            rclpy.try_shutdown()
    return {
        "samples": samples,
        "physics_ms": round(timings["physics"], 3),
        "physics_and_publish_ms": round(timings["codec"], 3),
        "physics_and_built_messages_ms": round(timings["built"], 3),
        "physics_and_publish_batch_read_only_ms": round(timings["batch_only"], 3),
        "publish_speedup": round((timings["built"] - timings["physics"]) / (timings["codec"] - timings["physics"]), 2),
        "budget_ms": 2.0,
    }
