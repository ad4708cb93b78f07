"""Random search for a scripted gait's stride, lift, lead and hip-pitch feedback (training/demos.py).

Why: a gait's demonstrations are only as good as its script, and the open-loop pace, bound and
gallop fall from some of their key poses. Each candidate runs 10 s from the nominal stand and from
every key pose of the task through the training environment; the score is the mean over starts
of min(v, v_target) / v_target times the share of the episode survived, so a candidate must both
stay up and move forward. Perturbations of the best so far, with some fresh uniform draws.

    python -m scripts.search_gait_script --task pace --iterations 60 --seed 0
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from a1_core.layouts import Layout
from a1_core.tasks import GAITS, get_task
from a1_saliency.metrics import GAIT_SPEED
from tqdm import tqdm

from training.demos import ScriptedGait
from training.env import A1LocomotionEnv

# (low, high) per parameter: stride and lift in rad, pitch gain in rad per unit g_x, lead in steps
BOUNDS = {"stride": (0.05, 0.6), "lift": (0.1, 1.0), "pitch_gain": (-3.0, 1.0), "lead": (0.0, 2.99)}


def script_of(task, steps_per_cycle: int, params: dict[str, float]) -> ScriptedGait:
    return ScriptedGait(
        task,
        steps_per_cycle,
        stride=params["stride"],
        lift=params["lift"],
        lead=int(params["lead"]),
        pitch_gain=params["pitch_gain"],
    )


def score(env: A1LocomotionEnv, script: ScriptedGait, target: float) -> tuple[float, list]:
    starts = [env.task.evaluation_case(0)[1], *env.task.key_poses]
    total, runs = 0.0, []
    for pose in starts:
        env.reset(options={"pose": pose})
        distance, steps = 0.0, 0
        for step in range(env.max_steps):
            _, _, terminated, _, info = env.step(env.bounds.to_action(script.joint_targets(step, env.estimator.states)))
            distance += float(info["velocity"][0])
            steps += 1
            if terminated:
                break
        speed = distance / steps
        runs.append((steps, round(speed, 3)))
        total += max(0.0, min(speed, target)) / target * steps / env.max_steps
    return total / len(starts), runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="pace", choices=GAITS)
    parser.add_argument("--iterations", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sigma", type=float, default=0.15, help="perturbation, as a share of each range")
    parser.add_argument("--fresh", type=float, default=0.2, help="share of fresh uniform draws")
    args = parser.parse_args()
    task = get_task(args.task)
    env = A1LocomotionEnv(
        task, Layout.named(args.task, phase=True), init_mode="key", seed=args.seed, velocity_frame="initial"
    )
    steps_per_cycle = int(round(env.estimator_config.gait_period * env.sim_config.control_rate_hz))
    target = GAIT_SPEED[args.task]
    rng = np.random.default_rng(args.seed)
    names = list(BOUNDS)
    lo, hi = np.array([BOUNDS[n][0] for n in names]), np.array([BOUNDS[n][1] for n in names])
    best = np.array([0.2, 0.5, -1.0, 1.0])
    best_score, best_runs = score(env, script_of(task, steps_per_cycle, dict(zip(names, best, strict=True))), target)
    bar = tqdm(range(args.iterations), desc=f"search {args.task}", unit="candidate")
    for _ in bar:
        if rng.random() < args.fresh:
            candidate = rng.uniform(lo, hi)
        else:
            candidate = np.clip(best + rng.normal(0.0, args.sigma, len(names)) * (hi - lo), lo, hi)
        params = dict(zip(names, candidate, strict=True))
        value, runs = score(env, script_of(task, steps_per_cycle, params), target)
        if value > best_score:
            best, best_score, best_runs = candidate, value, runs
        bar.set_postfix(best=f"{best_score:.3f}")
    params = {n: float(v) for n, v in zip(names, best, strict=True)}
    params["lead"] = int(params["lead"])
    print(json.dumps({"task": args.task, "score": best_score, "runs": best_runs, "script": params}, indent=2))


if __name__ == "__main__":
    main()
