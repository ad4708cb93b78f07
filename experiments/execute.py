"""Run one study episode (a RunSpec as a dict) and return its result as plain JSON-able data.

Two paths give the same kind of result: `rollout` (simulator, estimator and policy in one loop;
the parity test shows it equals the lockstep graph) and `graph` (the real node processes in
lockstep on a private ROS domain, recording a bag that is then analysed like any user's bag).
Open-loop settings replay a window of the source policy's joint targets (two gait periods by
default, from 2 s into a closed-loop episode from the same start on flat ground).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
# studies report on policies, so they start where eval.json does (the held-out test starts); the simulator's own
# randomness (terrain, noise) is seeded by the episode number on both paths
STUDY_SPLIT = "test"
STACK_CONFIG = ROOT / "ros_ws" / "src" / "a1_bringup" / "config" / "stack_lockstep.yaml"


def _finite(value: Any) -> Any:
    """JSON has no NaN: keep it out of result files."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def _saliency_summary(observations: np.ndarray, controller, run_id: str, threshold: float) -> dict[str, Any]:
    from a1_core.states import PHASE
    from a1_core.tasks import get_task
    from a1_saliency import saliency as sal
    from a1_saliency.analysis import analyze_episode
    from a1_saliency.bagdata import Episode

    episode = Episode(
        Path(run_id), list(controller.layout.entries), observations, np.arange(len(observations), dtype=np.int64)
    )
    analysis = analyze_episode(episode, controller, threshold)
    summary = analysis.summary()
    gait = get_task(controller.metadata.task).gait
    by_contact = None
    if gait is not None and PHASE in analysis.groups.columns:
        by_contact = sal.phase_share_by_contact(analysis.s, observations, analysis.groups, gait)
    return {
        "phase_share_by_contact": by_contact,
        "relative_importance": summary["relative_importance"],
        "relative_importance_max": summary["relative_importance_max"],
        "phase_share": summary["phase_share"],
        "phase_share_all_dims_floor": summary["phase_share_all_dims_floor"],  # the other convention, for the page
        "history_shares": summary["history_shares"],  # current vs past samples, for history layouts
        "key_states": summary["key_states"],
        "key_share": summary["key_share"],
        "dimension_importance": [float(v) for v in analysis.dimension],
        "dimension_groups": {n: [int(c) for c in cols] for n, cols in analysis.groups.columns.items()},
    }


def _open_loop_targets(controller, spec: dict[str, Any]) -> np.ndarray:
    """A window of the source policy's targets, `open_loop_periods` gait periods long."""
    from a1_sim.config import SimConfig

    from training.evaluate import run_case

    rate = controller.metadata.estimator.control_rate_hz
    window = int(round(spec["open_loop_periods"] * controller.metadata.gait_period * rate))
    start = int(round(spec["open_loop_start"] * rate))
    duration = (start + window) / rate + 1.0 / rate
    _, source = run_case(controller, spec["episode"], SimConfig(seed=spec["episode"]), duration)
    targets = np.array(source.joint_targets)
    if len(targets) < start + window:  # the source episode ended early (a fall): use its last window
        start = max(len(targets) - window, 0)
    return targets[start : start + window]


def run_rollout(spec: dict[str, Any]) -> dict[str, Any]:
    from a1_core.controller import PolicyController
    from a1_core.tasks import get_task
    from a1_sim.config import SimConfig

    from training.evaluate import STRICTER_BY_KIND, run_case

    controller = PolicyController.load(spec["policy"])
    sim = SimConfig.from_dict({"seed": spec["episode"], **spec["sim"]})
    open_loop = _open_loop_targets(controller, spec) if spec["open_loop"] else None
    case, record = run_case(controller, spec["episode"], sim, spec["duration"], open_loop, split=STUDY_SPLIT)
    result: dict[str, Any] = {"case": case["case"], "metrics": case["metrics"], "fell": case.get("fell")}
    result["success"] = case["success"]
    kind = get_task(controller.metadata.task).kind
    result["stricter"] = {flag: case[flag] for flag in STRICTER_BY_KIND[kind]}  # as run_case read them
    if spec["saliency"]:
        result["saliency"] = _saliency_summary(
            np.array(record.observations), controller, spec["setting"], spec["threshold"]
        )
    return result


@contextlib.contextmanager
def _domain_lease(run_key: str):
    """A ROS domain no other graph run on this machine holds (a lock file per domain, held for the run):
    two lockstep graphs on one domain would answer each other's simulators."""
    lock_dir = Path(tempfile.gettempdir()) / "a1-bench-domains"
    lock_dir.mkdir(exist_ok=True)
    first = zlib.crc32(run_key.encode()) % 100
    for offset in range(100):
        domain = 1 + (first + offset) % 100
        handle = (lock_dir / f"{domain}.lock").open("w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        try:
            yield domain
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()
        return
    raise RuntimeError("all ROS domains 1-100 are held by other a1-bench graph runs on this machine")


def run_graph(spec: dict[str, Any], run_key: str) -> dict[str, Any]:
    """Lockstep node graph with the recorder; metrics (and saliency) from the recorded bag."""
    from a1_core.controller import PolicyController
    from a1_core.tasks import get_task, is_fallen
    from a1_saliency.bagdata import load_episode
    from a1_saliency.metrics import task_metrics

    from training.evaluate import case_success, stricter_readings

    controller = PolicyController.load(spec["policy"])
    task = get_task(controller.metadata.task)
    name, pose = task.evaluation_case(spec["episode"], STUDY_SPLIT)
    from a1_bringup.stack import node_key

    config = {node_key(k): v for k, v in yaml.safe_load(STACK_CONFIG.read_text()).items()}
    sim = config["a1_sim"]["ros__parameters"]
    sim["duration"] = float(spec["duration"])
    sim["sim"] = {**sim.get("sim", {}), "seed": spec["episode"], **spec["sim"]}
    sim["initial_pose"] = {
        "height": float(pose.height),
        "roll": float(pose.roll),
        "pitch": float(pose.pitch),
        "yaw": float(pose.yaw),
        "joints": [float(v) for v in pose.joints],
    }
    config["a1_policy"]["ros__parameters"]["policy"] = spec["policy"]
    with tempfile.TemporaryDirectory(prefix="a1-bench-") as tmp, _domain_lease(run_key) as domain:
        tmp_path = Path(tmp)
        params = tmp_path / "params.yaml"
        params.write_text(yaml.safe_dump(config))
        bag = tmp_path / "bag"
        env = dict(os.environ)
        env.update(
            ROS_DOMAIN_ID=str(domain),
            ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
            ROS_HOME=str(tmp_path / "ros"),
            ROS_LOG_DIR=str(tmp_path / "ros" / "log"),
        )
        command = [sys.executable, "-m", "a1_bringup.stack", "run", str(params), "--record", str(bag)]
        command += ["--log-dir", str(tmp_path / "logs")]
        started = time.monotonic()
        done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
        if done.returncode != 0:
            raise RuntimeError(f"a1-stack exited with {done.returncode}: {done.stdout[-400:]} {done.stderr[-400:]}")
        wall = time.monotonic() - started
        episode = load_episode(bag, controller.metadata, warn=lambda _: None)
        if episode.trajectory is None:
            raise RuntimeError(f"{bag}: the bag has no ground truth for the metrics")
        metrics = task_metrics(episode.trajectory, task.name)
        # a fall as the rollout path counts it (training.evaluate.fell): any step after the reset sample
        traj = episode.trajectory
        if traj.body_ground_contact is None:
            raise RuntimeError(f"{bag}: the bag's ground truth has no body contacts")
        down = any(map(is_fallen, traj.base_orientation[1:], traj.body_ground_contact[1:]))
        fell = None if task.kind_spec.starts_fallen else down  # as training.evaluate.run_case
        result: dict[str, Any] = {"case": name, "metrics": metrics, "fell": fell, "graph_wall_s": wall}
        result["success"] = case_success(task, metrics, down)
        result["stricter"] = stricter_readings(task, metrics, down)
        if spec["saliency"]:
            result["saliency"] = _saliency_summary(episode.observations, controller, spec["setting"], spec["threshold"])
    return result


def run_one(spec: dict[str, Any], run_key: str) -> dict[str, Any]:
    """Entry point for every backend: returns the spec, the result and how long it took."""
    import torch

    torch.set_num_threads(1)
    started = time.perf_counter()
    result = run_graph(spec, run_key) if spec["path"] == "graph" else run_rollout(spec)
    result["metrics"] = {k: _finite(float(v)) for k, v in result["metrics"].items()}
    return {"run_id": run_key, "spec": spec, "result": result, "seconds": round(time.perf_counter() - started, 2)}
