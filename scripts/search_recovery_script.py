"""Random search for the leg poses of the scripted self-righting routine (training/demos.py).

Why: the routine seeds recovery training with demonstrations, so it has to stand up from the
paper's three test poses and from random drops. Its four leg poses are hard to guess (hip pitches
beyond -3 rad swing the legs over the back), so they are searched in the simulator: each candidate
runs 4 s from every start pose through the training environment (the estimator's gravity vector,
as the policy sees it) and scores 1 + (3 - T)/3 for standing at time T <= 3 s, plus the share of
the last second spent standing. Perturbations of the best so far, with some fresh uniform draws.

    python -m scripts.search_recovery_script --iterations 200 --random-poses 12 --seed 3
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from typing import Any

import numpy as np
from a1_core import convention as cv
from a1_core.layouts import Layout
from a1_core.poses import InitialPose
from a1_core.tasks import RECOVERY_KEY_POSE, get_task
from a1_saliency.metrics import is_standing
from tqdm import tqdm

from training.demos import ScriptedRecovery
from training.env import A1LocomotionEnv

POSE_FIELDS = ("back_lower", "back_upper", "side_lower", "side_upper")
SECONDS = 4.0
STAND_WITHIN = 3.0


def script_of(vector: np.ndarray) -> ScriptedRecovery:
    legs = np.asarray(vector, dtype=np.float64).reshape(4, 3)
    poses: dict[str, Any] = {name: tuple(map(float, leg)) for name, leg in zip(POSE_FIELDS, legs, strict=True)}
    return ScriptedRecovery(**poses)


def vector_of(script: ScriptedRecovery) -> np.ndarray:
    return np.concatenate([getattr(script, name) for name in POSE_FIELDS])


def run_case(env: A1LocomotionEnv, script: ScriptedRecovery, pose: InitialPose) -> tuple[float | None, float]:
    """Time of first standing (None if never) and the share of the last second spent standing."""
    env.reset(options={"pose": pose})
    steps = int(SECONDS * env.sim_config.control_rate_hz)
    last = int(env.sim_config.control_rate_hz)
    first, held = None, 0
    for k in range(steps):
        truth = env.sim.ground_truth()
        standing = bool(is_standing(truth.base_position[2], env.estimator.states["gravity_vector"]))
        if standing and first is None:
            first = k / env.sim_config.control_rate_hz
        held += standing and k >= steps - last
        env.step(env.bounds.to_action(script.joint_targets(k, env.estimator.states)))
    return first, held / last


def score(env: A1LocomotionEnv, script: ScriptedRecovery, poses: list[InitialPose]) -> tuple[float, list]:
    total, times = 0.0, []
    for pose in poses:
        first, held = run_case(env, script, pose)
        times.append(first)
        if first is not None and first <= STAND_WITHIN:
            total += 1.0 + (STAND_WITHIN - first) / STAND_WITHIN
        total += held
    return total / len(poses), times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=200)
    parser.add_argument("--random-poses", type=int, default=12, help="random drops besides the three test poses")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sigma", type=float, default=0.2, help="perturbation (rad) of the best poses so far")
    parser.add_argument("--fresh", type=float, default=0.05, help="share of fresh uniform draws")
    args = parser.parse_args()
    task = get_task("recovery")
    env = A1LocomotionEnv(task, Layout.named("full"), seed=args.seed)
    poses = [task.key_poses[RECOVERY_KEY_POSE[name]] for name in ("back", "left_side", "right_side")]
    pose_rng = np.random.default_rng(123)
    poses += [task.random_pose(pose_rng) for _ in range(args.random_poses)]
    lo, hi = np.tile(cv.JOINT_LOWER[:3], 4), np.tile(cv.JOINT_UPPER[:3], 4)
    rng = np.random.default_rng(args.seed)
    best = vector_of(ScriptedRecovery())
    best_score, best_times = score(env, script_of(best), poses)
    bar = tqdm(range(args.iterations), desc="search", unit="candidate")
    for _ in bar:
        fresh = rng.random() < args.fresh
        candidate = rng.uniform(lo, hi) if fresh else np.clip(best + rng.normal(0.0, args.sigma, 12), lo, hi)
        value, times = score(env, script_of(candidate), poses)
        if value > best_score:
            best, best_score, best_times = candidate, value, times
        bar.set_postfix(best=f"{best_score:.3f}", stood=sum(t is not None and t <= STAND_WITHIN for t in best_times))
    result = {
        "score": best_score,
        "stand_times": best_times,
        "script": {k: v for k, v in asdict(script_of(best)).items() if k in POSE_FIELDS},
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
