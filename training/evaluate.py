"""Roll a policy out from the paper's test poses and write its task metrics and success as JSON.

Recovery: from lying on its back, on its left and on its right side; success = standing (height
>= 0.22 m, tilt < 15 deg) within 3 s and until the episode's end (10 s). Gaits: 10 s from `episodes`
starts; success = no fall, mean forward velocity >= 80% of the target (0.4 m/s for trotting) and heading
within 15 deg (the direction of the mean horizontal velocity). A gait that also keeps its base's yaw within
15 deg of the start heading at every step holds its heading (`holds_heading`; eval.json counts these episodes
as `successes_heading_held`): the criterion alone passes a robot that walks an S or an arc whose mean velocity
points ahead. Two splits of starts (TaskSpec.evaluation_case): "validation" (gaits: the stand with joints
perturbed by up to +-0.05 rad, seeds 0, 1, ...; recovery: its three poses tilted, moved and dropped a little,
`RECOVERY_VALIDATION_MOVES`) chooses between policies (training's test episodes, `a1-train select`); "test" (the
stand and each key pose in turn, perturbed from disjoint seeds; recovery's three poses as they are) is what
eval.json reports.
eval.json files written before the split (no "split" field) hold validation starts.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
from a1_core.controller import PolicyController
from a1_core.poses import InitialPose
from a1_core.tasks import TaskSpec, evaluation_seed, fallen, for_kind, get_task
from a1_saliency.metrics import Trajectory, kind_metrics, task_metrics
from a1_sim.config import SimConfig
from a1_sim.rollout import RolloutRecord, rollout
from a1_sim.simulator import A1Simulator

STAND_WITHIN = 3.0  # s
HEADING_WITHIN = 15.0  # deg
SPEED_FRACTION = 0.8  # of the task's target speed


def trajectory_of(record: RolloutRecord, dt: float) -> Trajectory:
    truths = record.truths
    return Trajectory(
        np.array([t.base_position for t in truths]),
        np.array([t.base_orientation for t in truths]),
        np.array([t.base_linear_velocity for t in truths]),
        np.array([t.foot_positions for t in truths]),
        np.array(record.joint_torques) if record.joint_torques else np.zeros((1, 12)),
        dt,
    )


def fell(record: RolloutRecord) -> bool:
    return any(fallen(t) for t in record.truths[1:])


def case_success(task: TaskSpec, metrics: dict[str, float], down: bool) -> bool:
    """The training issue's criterion for one episode, its task kind's (SUCCESS_BY_KIND)."""
    return for_kind(SUCCESS_BY_KIND, task, "training.evaluate.SUCCESS_BY_KIND")(task, metrics, down)


def _recovery_success(task: TaskSpec, metrics: dict[str, float], down: bool) -> bool:
    """Stands within 3 s and stays standing to the episode's end (time_to_stand is that lasting stand's start)."""
    stand = metrics["time_to_stand"]
    return bool(np.isfinite(stand) and stand <= STAND_WITHIN)


def _gait_success(task: TaskSpec, metrics: dict[str, float], down: bool) -> bool:
    """Keeps 80% of the target speed with the heading within 15 deg, and no fall."""
    return bool(
        not down
        and metrics["mean_forward_velocity"] >= SPEED_FRACTION * task.desired_velocity
        and metrics["heading_error_deg"] <= HEADING_WITHIN
    )


SUCCESS_BY_KIND: dict[str, Callable[[TaskSpec, dict[str, float], bool], bool]] = {  # one per TASK_KINDS
    "gait": _gait_success,
    "recovery": _recovery_success,
}


def holds_heading(task: TaskSpec, metrics: dict[str, float], down: bool) -> bool:
    """The gait criterion with the base's yaw, not only the mean velocity, within 15 deg of the start heading
    throughout. A stricter count reported beside the criterion, which stays the issue's (and the one that first
    success and selection were measured with)."""
    if "max_yaw_drift_deg" not in metrics:
        raise ValueError(f"holding a heading is a gait's figure; task '{task.name}' is a {task.kind}")
    return _gait_success(task, metrics, down) and metrics["max_yaw_drift_deg"] <= HEADING_WITHIN


# per kind: stricter readings of an episode, each a per-case flag whose count eval.json reports as
# `successes_<flag>` beside `successes` (`successes_heading_held`)
STRICTER_BY_KIND: dict[str, dict[str, Callable[[TaskSpec, dict[str, float], bool], bool]]] = {
    "gait": {"heading_held": holds_heading},
    "recovery": {},
}


def stricter_readings(task: TaskSpec, metrics: dict[str, float], down: bool) -> dict[str, bool]:
    """Each stricter reading of one episode that the task's kind has, by flag (a gait's heading_held)."""
    readings = for_kind(STRICTER_BY_KIND, task, "training.evaluate.STRICTER_BY_KIND")
    return {flag: reading(task, metrics, down) for flag, reading in readings.items()}


STRICTER_PREFIX = "successes_"  # eval.json's (and a first-success row's) count of a stricter reading's episodes


def stricter_count(flag: str) -> str:
    """The field that counts the episodes meeting stricter reading `flag` (`successes_heading_held`)."""
    return STRICTER_PREFIX + flag


def stricter_counts(result: dict) -> dict[str, int]:
    """An evaluation's counts of episodes for each stricter reading it recorded, by field name."""
    return {k: v for k, v in result.items() if k.startswith(STRICTER_PREFIX)}


def run_case(
    controller: PolicyController,
    index: int,
    sim_config: SimConfig | None = None,
    duration: float = 10.0,
    open_loop_targets: np.ndarray | None = None,
    split: str = "test",
) -> tuple[dict, RolloutRecord]:
    """One evaluation episode from start `index` of `split` (see TaskSpec.evaluation_case)."""
    task = get_task(controller.metadata.task)
    name, pose = task.evaluation_case(index, split)
    # a gait's start is a seeded perturbation and its simulator takes the same seed; a fallen start's poses are
    # the task's own (validation's moves are seeded in evaluation_case), its simulator seed 0
    fallen_start = task.kind_spec.starts_fallen
    config = sim_config or SimConfig(seed=0 if fallen_start else evaluation_seed(index, split))
    record = rollout(controller, config, pose, duration, open_loop_targets=open_loop_targets)
    dt = 1.0 / controller.metadata.estimator.control_rate_hz
    metrics = task_metrics(trajectory_of(record, dt), task.name)
    down = fell(record)
    case = {"case": name, "metrics": metrics, "success": case_success(task, metrics, down)}
    if not fallen_start:  # an episode that starts fallen (recovery): "fell" means nothing there
        case["fell"] = down
    case |= stricter_readings(task, metrics, down)
    return case, record


def drop_poses(count: int, seed: int) -> list[InitialPose]:
    """`count` random recovery starts from `seed`, each drawn again while a leg would lie inside the body (as
    training draws its starts): a self-intersecting start is one the physics resolves violently."""
    task = get_task("recovery")
    rng = np.random.default_rng(seed)
    checker = A1Simulator(SimConfig(seed=0))
    try:
        return [checker.draw_clear_pose(lambda: task.random_pose(rng)) for _ in range(count)]
    finally:
        checker.close()


def random_drops(controller: PolicyController, count: int, duration: float = 4.0, seed: int = 1000) -> dict:
    """Recovery beyond the three test poses: stand within 3 s after `count` random-pose drops (the
    training initialisation's distribution, from seed `seed`, which training never uses)."""
    task = get_task(controller.metadata.task)
    if not task.kind_spec.starts_fallen:
        raise ValueError(f"random drops are a balance-recovery evaluation; this policy is for a {task.kind}")
    dt = 1.0 / controller.metadata.estimator.control_rate_hz
    times = []
    for pose in drop_poses(count, seed):
        record = rollout(controller, SimConfig(seed=0), pose, duration)
        times.append(task_metrics(trajectory_of(record, dt), task.name)["time_to_stand"])
    stood = [t for t in times if np.isfinite(t) and t <= STAND_WITHIN]
    return {"episodes": count, "seed": seed, "successes": len(stood), "stand_times": times}


def evaluate(
    policy: str | Path, episodes: int = 10, duration: float = 10.0, drops: int = 0, split: str = "test"
) -> dict:
    """The policy's task metrics and successes over the starts of `split`: "test" for what is reported
    (eval.json), "validation" for choosing between policies (never the starts that are reported)."""
    controller = PolicyController.load(policy)
    task = get_task(controller.metadata.task)
    count = task.kind_spec.test_starts or episodes
    cases = [run_case(controller, index, duration=duration, split=split)[0] for index in range(count)]
    starts = [task.evaluation_case(index, split)[1] for index in range(count)]
    distinct = {(round(p.height, 6), round(p.roll, 6), round(p.pitch, 6), *np.round(p.joints, 6)) for p in starts}
    keys = [k for k in cases[0]["metrics"] if not k.endswith("_deg") and k != "time_to_stand"]
    summary = {k: float(np.nanmean([c["metrics"][k] for c in cases])) for k in keys}
    extra = {"random_drops": random_drops(controller, drops)} if drops else {}
    return {
        "policy": str(policy),
        "task": task.name,
        "layout": controller.layout.to_dict(),
        "episodes": len(cases),
        "split": split,
        "distinct_starts": len(distinct),
        # since session 10 a gait's s_v and s_psi are in the robot's heading frame (the paper's); older eval.json
        # files, without this field, took the initial heading
        **kind_metrics(task.name).evaluation_fields,
        "successes": int(sum(c["success"] for c in cases)),
        **{stricter_count(flag): int(sum(c[flag] for c in cases)) for flag in STRICTER_BY_KIND[task.kind]},
        "mean_metrics": summary,
        "cases": cases,
        **extra,
    }


def ranking(result: dict) -> tuple[int, float]:
    """How evaluations of rival policies compare: successes first, then the overall task metric."""
    return result["successes"], result["mean_metrics"]["overall"]


def main(policy: str, out: str | None, episodes: int, drops: int = 0) -> None:
    target = Path(out or Path(policy) / "eval.json")
    if target.is_dir() or not target.parent.is_dir():  # checked before minutes of rollouts, not after
        raise SystemExit(f"a1-train: --out {target} must be a file path in an existing folder")
    result = evaluate(policy, episodes, drops=drops)
    text = json.dumps(result, indent=2) + "\n"
    target.write_text(text)
    m = result["mean_metrics"]
    print(
        f"{result['task']}: {result['successes']}/{result['episodes']} successful, overall {m['overall']:.3f}, "
        + ", ".join(f"{k} {v:.3f}" for k, v in m.items() if k != "overall")
    )
    if drops:
        print(f"random drops: stood within {STAND_WITHIN:.0f} s in {result['random_drops']['successes']}/{drops}")
