"""`a1-stack run CONFIG.yaml`: start the node graph as separate processes, as `ros2 launch` would.

For environments without ros2cli/launch (the project's venv): the same parameter file the launch
file uses, one process per node, progress from /clock, and a clean stop of every process (also
on Ctrl-C): the simulator, policy and estimator first, then the live saliency node once it has worked off
the steps it holds, the recorder last so the bag holds everything.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import yaml
from a1_core.arg_types import non_negative_float
from a1_core.nested import flatten
from a1_core.topics import NODE_NAMES
from a1_sim import sim_parameters
from a1_sim.config import SCENARIOS, SimConfig

# the nodes' names, as their parameter files key them (one table: a1_core.topics)
SIM, ESTIMATOR, POLICY = NODE_NAMES["sim"], NODE_NAMES["estimator"], NODE_NAMES["policy"]
SALIENCY, RECORDER = NODE_NAMES["saliency"], NODE_NAMES["recorder"]
NODES = {  # parameter-file key -> python module of the node
    RECORDER: "a1_bag_transport.recorder_node",
    SALIENCY: "a1_policy.saliency_node",
    ESTIMATOR: "a1_policy.estimator_node",
    POLICY: "a1_policy.policy_node",
    SIM: "a1_sim.sim_node",
}
COMPOSED = "a1_policy.control_node"  # --compose: the estimator and the policy in one process


@dataclass
class Child:
    name: str
    process: subprocess.Popen
    log_path: Path


VALID_NODE_NAME = re.compile(r"/?([A-Za-z_][A-Za-z0-9_]*/)*[A-Za-z_][A-Za-z0-9_]*")  # rcl's rules, namespaced


class ConfigError(SystemExit):
    """A setting the launcher refuses: one line on stderr and exit code 2, before any process starts."""

    def __init__(self, message: str) -> None:
        print(f"a1-stack: {message}", file=sys.stderr, flush=True)
        super().__init__(2)


COMMON_PARAMETERS = {"use_sim_time"}  # every ROS 2 node has it


def known_parameters() -> dict[str, set[str]]:
    """Each node's parameter names, from the nodes' own declarations (nested names joined with '.')."""
    from a1_bag_transport import recorder_params
    from a1_policy import node_parameters as nodes  # the tables alone: no rclpy, no torch

    return {
        SIM: sim_parameters.known_parameters(),
        ESTIMATOR: nodes.estimator_parameters(),
        POLICY: set(nodes.POLICY_PARAMETERS),
        RECORDER: set(recorder_params.PARAMETERS),
        SALIENCY: set(nodes.SALIENCY_PARAMETERS),
    }


def validate_config(config: object, path: Path) -> None:
    """Unknown nodes or parameters (a typo), a missing ros__parameters section, an unknown scenario
    or a duration that is not a number of seconds: one error each, before anything starts."""
    import difflib

    if not isinstance(config, dict):
        raise ConfigError(f"{path}: holds {type(config).__name__}, not a mapping of node names to parameters")
    known = known_parameters()
    for node, section in config.items():
        if node not in known:
            hint = difflib.get_close_matches(str(node), known, n=1)
            raise ConfigError(
                f"{path}: unknown node '{node}'"
                + (f" (did you mean '{hint[0]}'?)" if hint else f"; the nodes are {', '.join(known)}")
            )
        if not isinstance(section, dict) or set(section) != {"ros__parameters"}:
            raise ConfigError(f"{path}: {node} must hold exactly one key, 'ros__parameters'")
        params = section["ros__parameters"] or {}
        if not isinstance(params, dict):
            raise ConfigError(f"{path}: {node}.ros__parameters must be a mapping of parameter names to values")
        names = known[node] | COMMON_PARAMETERS
        for name in flatten(params):
            if name not in names:
                hint = difflib.get_close_matches(name, names, n=1)
                raise ConfigError(
                    f"{path}: unknown parameter {node}.{name}"
                    + (f" (did you mean '{hint[0]}'?)" if hint else "")
                    + "; remove it or fix its name"
                )


def validate_sim(sim: dict, path: Path) -> SimConfig:
    """The sim's settings as the node will read them: a known scenario and mode, a sensible duration; returns
    its SimConfig."""
    mode = sim.get("mode", sim_parameters.PARAMETERS["mode"].default)
    if mode not in sim_parameters.MODES:
        raise ConfigError(f"{path}: a1_sim.mode '{mode}' is not one of {', '.join(sim_parameters.MODES)}")
    duration = sim.get("duration", sim_parameters.PARAMETERS["duration"].default)
    if isinstance(duration, bool) or not isinstance(duration, int | float) or not duration >= 0:
        raise ConfigError(f"{path}: a1_sim.duration {duration!r} must be a number of seconds >= 0")
    if duration == 0 and mode == "lockstep":
        raise ConfigError(
            f"{path}: a1_sim.duration is 0 in lockstep, which would run as fast as the CPU allows without end; "
            "give the simulated seconds (--duration S)"
        )
    try:
        return SimConfig.from_dict(sim.get("sim", {}))
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{path}: a1_sim.sim: {err}") from None


WILDCARD = "/**/"  # parameter-file keys that match the node in any namespace


def node_key(key: object) -> object:
    """A parameter file's node key without a leading /**/ or / (so `a1_sim`, `/a1_sim` and `/**/a1_sim` agree)."""
    if isinstance(key, str):
        for prefix in (WILDCARD, "/"):
            if key.startswith(prefix):
                return key[len(prefix) :]
    return key


def load_config(path: Path, args: argparse.Namespace) -> dict:
    try:
        config = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"cannot read {path}: {err}") from None
    if isinstance(config, dict):
        config = {node_key(k): v for k, v in config.items()}
    validate_config(config, path)
    if args.duration is not None and not args.duration > 0:
        raise ConfigError(f"--duration {args.duration:g} must be a positive number of simulated seconds")
    if args.record and args.recorder_node:
        raise ConfigError(
            "--record starts the stack's own recorder and --recorder-node waits for one you start: give only one"
        )
    if args.recorder_node is not None and not VALID_NODE_NAME.fullmatch(args.recorder_node):
        raise ConfigError(
            f"--recorder-node {args.recorder_node!r} is not a ROS node name (letters, digits and underscores, not "
            "starting with a digit; a leading / for an absolute name); ros2 bag record's is rosbag2_recorder"
        )
    if args.record and Path(args.record).exists():
        raise ConfigError(f"--record {args.record} already exists; choose a new bag folder or remove it")
    for key in (SIM, ESTIMATOR, POLICY):
        config.setdefault(key, {}).setdefault("ros__parameters", {})
    sim = config[SIM]["ros__parameters"]
    if args.mode:
        sim["mode"] = args.mode
    if args.duration is not None:
        sim["duration"] = float(args.duration)
    if args.scenario:
        sim.setdefault("sim", {})["scenario"] = args.scenario
    if args.seed is not None:
        sim.setdefault("sim", {})["seed"] = int(args.seed)
    sim_config = validate_sim(sim, path)
    policy = config[POLICY]["ros__parameters"]
    if args.policy:
        policy["policy"] = str(args.policy)
    if not policy.get("policy"):
        raise ConfigError("no policy: pass --policy DIR or set a1_policy.policy in the config")
    policy_dir = Path(policy["policy"]).expanduser()
    if not policy_dir.is_absolute():
        candidates = [Path.cwd() / policy_dir, path.parent / policy_dir]
        policy_dir = next((c for c in candidates if c.exists()), candidates[0])
    policy["policy"] = str(policy_dir.resolve())
    config.setdefault(ESTIMATOR, {}).setdefault("ros__parameters", {})
    configure_estimator_from_policy(config[ESTIMATOR]["ros__parameters"], policy_dir, path)
    check_control_rate(sim_config, config[ESTIMATOR]["ros__parameters"]["control_rate_hz"], policy_dir, path)
    if args.live_saliency:
        config.setdefault(SALIENCY, {}).setdefault("ros__parameters", {})["policy"] = policy["policy"]
    if args.record:
        config.setdefault(RECORDER, {}).setdefault("ros__parameters", {})["output"] = str(Path(args.record).resolve())
    else:
        config.pop(RECORDER, None)
    if args.recorder_node:  # a recorder started by hand: every waiting node waits for it by its name
        for key in (SIM, ESTIMATOR, POLICY, *([SALIENCY] if SALIENCY in config else [])):
            params = config.setdefault(key, {}).setdefault("ros__parameters", {})
            params.update(recorder_node=args.recorder_node, wait_for_recorder=True)
    return config


def configure_estimator_from_policy(params: dict, policy_dir: Path, config_path: Path) -> None:
    """The policy's checkpoint owns how its inputs are made (filter rate and cutoff, contact model, gait
    period, velocity source, control rate): copy its settings into the estimator's parameters, and refuse
    a parameter file that says otherwise instead of feeding the policy inputs it was not trained on."""
    from a1_core.policy_metadata import CheckpointError, PolicyMetadata

    source = policy_dir / "policy.json"
    try:
        trained = PolicyMetadata.from_dict(json.loads(source.read_text()), str(source)).estimator.to_dict()
    except (OSError, ValueError, CheckpointError) as err:
        raise ConfigError(f"cannot read the policy's settings: {err}") from None
    for key, value in trained.items():
        if key in params and params[key] != value:
            raise ConfigError(
                f"{config_path}: a1_estimator.{key} is {params[key]!r} but {policy_dir} was trained "
                f"with {value!r}; remove it from the parameter file (the policy sets it)"
            )
        params[key] = value


def check_control_rate(sim: SimConfig, trained_hz: float, policy_dir: Path, config_path: Path) -> None:
    """The simulator must step the policy at the rate it was trained at: at another, the estimator's control
    instants never line up with the simulator's and the graph waits for ever (a lockstep run hung)."""
    sim_hz = sim.control_rate_hz
    if abs(sim_hz - trained_hz) > 1e-9:
        raise ConfigError(
            f"{config_path}: a1_sim.sim.control_rate_hz is {sim_hz:g} but {policy_dir} was trained at "
            f"{trained_hz:g} Hz; remove it from the parameter file or set {trained_hz:g}"
        )


def start(name: str, module: str, params_file: Path, log_dir: Path, namespace: str = "") -> Child:
    log_path = log_dir / f"{name}.log"
    log = open(log_path, "w")  # noqa: SIM115 - the child owns it until it exits
    profile_dir = os.environ.get("A1_PROFILE_DIR")  # developer hook: one cProfile file per node
    profiler = ["-m", "cProfile", "-o", str(Path(profile_dir) / f"{name}.prof")] if profile_dir else []
    cmd = [sys.executable, "-u", *profiler, "-m", module, "--ros-args", "--params-file", str(params_file)]
    if namespace:  # the graph and its simulated clock move under the namespace: each robot keeps its own time
        cmd += ["-r", f"__ns:={namespace}", "-r", f"/clock:={namespace}/clock"]
    proc = subprocess.Popen(
        cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True, preexec_fn=_stop_with_parent
    )
    return Child(name, proc, log_path)


def _stop_with_parent() -> None:
    """In the child before exec: the kernel sends SIGINT (a clean stop: the recorder finalises its bag)
    when the launcher dies, even by SIGKILL, so no node outlives it (Linux; elsewhere a no-op)."""
    if sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(pr_set_pdeathsig, signal.SIGINT)


def stop(children: list[Child], timeout: float = 10.0) -> None:
    for child in children:
        if child.process.poll() is None:
            child.process.send_signal(signal.SIGINT)
            try:
                child.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                child.process.kill()
                child.process.wait()


def tail(path: Path, lines: int = 5) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").strip().splitlines()[-lines:])
    except OSError:
        return ""


class ClockWatcher:
    """Follows simulated time in a background thread for the progress display.

    It reads the stamps of the estimator's phase topic (once per control period) rather than /clock
    (500 Hz in realtime mode), so the launcher costs the graph next to nothing: the estimator writes it after
    the /a1/feedback_states the policy waits for (not /a1/policy_step, whose subscribers a recording policy
    counts before its first answer).
    """

    def __init__(self, namespace: str = "") -> None:
        import rclpy
        from a1_msgs.msg import FeedbackState
        from a1_ros import ros_io

        self.sim_time = 0.0
        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, args=["a1-stack"])
        self.node = rclpy.create_node("a1_stack_monitor", context=self.context, namespace=namespace or None)
        self._stamp_ns = ros_io.header_stamp_ns
        topic = ros_io.feedback_topic("phase")
        self.node.create_subscription(FeedbackState, topic, self._on_stamp, ros_io.PER_STATE_QOS, raw=True)
        self.executor = ros_io.make_executor(self.context, events_allowed=False)  # A1_EXECUTOR=events: the nodes
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        with contextlib.suppress(Exception):  # the context is shut down under it at exit
            self.executor.spin()

    def _on_stamp(self, data: bytes) -> None:
        self.sim_time = self._stamp_ns(data) * 1e-9

    def close(self) -> None:
        self._rclpy.try_shutdown(context=self.context)  # wakes the spinning executor
        self.executor.shutdown(timeout_sec=2.0)
        self.thread.join(timeout=2.0)
        self.node.destroy_node()


def run(args: argparse.Namespace) -> int:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    namespace = _namespace(args.namespace)
    config = load_config(Path(args.config), args)
    sim = config[SIM]["ros__parameters"]
    duration = float(sim.get("duration", 0.0))
    log_dir = Path(args.log_dir or tempfile.mkdtemp(prefix="a1_stack_"))
    log_dir.mkdir(parents=True, exist_ok=True)
    recording, live_saliency = RECORDER in config or bool(args.recorder_node), SALIENCY in config
    sim.setdefault("wait_for_subscribers", 1 + recording)  # the estimator, and the recorder when recording
    sim.setdefault("wait_for_recorder", recording)
    sim.setdefault("wait_for_saliency", live_saliency)
    config[POLICY]["ros__parameters"].setdefault("wait_for_saliency", live_saliency)
    if recording:  # their first outputs wait for the recorder to match their publishers
        config[POLICY]["ros__parameters"].setdefault("wait_for_recorder", True)
        config.setdefault(ESTIMATOR, {}).setdefault("ros__parameters", {}).setdefault("wait_for_recorder", True)
        if live_saliency:
            config[SALIENCY]["ros__parameters"].setdefault("wait_for_recorder", True)
    params_file = log_dir / "params.yaml"
    # /**/ keys: the file configures the nodes in whatever namespace they run
    params_file.write_text(yaml.safe_dump({WILDCARD + k: v for k, v in config.items()}, sort_keys=False))
    children: list[Child] = []
    interrupted = False

    def on_signal(signum, frame):
        nonlocal interrupted
        interrupted = True

    previous = signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    watcher = ClockWatcher(namespace)
    code = 0
    try:
        for name, module in NODES.items():
            if name not in config or (args.compose and name == POLICY):
                continue
            if args.compose and name == ESTIMATOR:
                name, module = "a1_control", COMPOSED

            if name == SIM:
                time.sleep(args.startup_wait)  # let the other nodes subscribe before the first sample
            children.append(start(name, module, params_file, log_dir, namespace))
        sim_child = children[-1]
        print(f"a1-stack: {len(children)} processes, logs in {log_dir}", flush=True)
        with Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            TextColumn("{task.fields[t]}"),
            TimeElapsedColumn(),
            transient=not sys.stdout.isatty(),
        ) as progress:
            task = progress.add_task(f"{sim.get('mode', 'lockstep')} sim", total=duration or None, t="")
            while not interrupted:
                if sim_child.process.poll() is not None:
                    break
                failed = [c for c in children if c.process.poll() not in (None, 0)]
                if failed:
                    break
                progress.update(task, completed=watcher.sim_time, t=f"{watcher.sim_time:6.2f} s simulated")
                time.sleep(0.1)
            progress.update(task, completed=watcher.sim_time, t=f"{watcher.sim_time:6.2f} s simulated")
        failed = [c for c in children if c.process.poll() not in (None, 0)]
        for child in failed:
            print(
                f"a1-stack: {child.name} exited with code {child.process.returncode}:\n{tail(child.log_path)}",
                file=sys.stderr,
                flush=True,
            )
            code = 2
        if interrupted:
            print("a1-stack: interrupted, stopping the graph", flush=True)
            code = code or 130
    finally:
        # downstream last: the saliency node works off the policy steps it has, then the recorder takes it all
        last = (SALIENCY, RECORDER)
        stop([c for c in children if c.name not in last])
        for name in last:
            stop([c for c in children if c.name == name])
        watcher.close()
        signal.signal(signal.SIGINT, previous)
    if RECORDER in config and code in (0, 130):
        print(f"a1-stack: bag written to {config[RECORDER]['ros__parameters']['output']}", flush=True)
    return code


def _namespace(value: str | None) -> str:
    """`--namespace robot2` as the absolute namespace /robot2 ("" for the root)."""
    if not value or value.strip("/") == "":
        return ""
    name = "/" + value.strip("/")
    if not all(
        part and (part[0].isalpha() or part[0] == "_") and part.replace("_", "").isalnum()
        for part in name[1:].split("/")
    ):
        raise ConfigError(f"--namespace {value!r} is not a ROS namespace (letters, digits and _, separated by /)")
    return name


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="a1-stack", description="Run the A1 node graph without ros2 launch.")
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="start the graph from a parameter file")
    r.add_argument("config", help="ROS 2 parameter file (e.g. ros_ws/src/a1_bringup/config/stack_lockstep.yaml)")
    r.add_argument("--policy", help="policy folder (overrides a1_policy.policy)")
    r.add_argument("--scenario", choices=SCENARIOS)
    r.add_argument("--mode", choices=sim_parameters.MODES)
    r.add_argument("--duration", type=float, help="simulated seconds (0: until Ctrl-C)")
    r.add_argument("--seed", type=int)
    r.add_argument("--record", help="record a bag to this folder")
    r.add_argument(
        "--recorder-node",
        help="start no recorder; wait for one you start under this node name (ros2 bag record's: rosbag2_recorder)",
    )
    r.add_argument("--log-dir", help="where the node logs go (default: a temporary folder)")
    r.add_argument(
        "--compose", action="store_true", help="run the estimator and the policy node in one process (one executor)"
    )
    r.add_argument(
        "--live-saliency", action="store_true", help="also publish each step's per-state importance on a1/saliency"
    )
    r.add_argument("--namespace", help="run the whole graph under this namespace (two robots can share a domain)")
    r.add_argument(
        "--startup-wait", type=non_negative_float, default=1.5, help="seconds between starting the nodes and the sim"
    )
    args = parser.parse_args(argv)
    os.environ.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    raise SystemExit(run(args))


if __name__ == "__main__":
    main()
