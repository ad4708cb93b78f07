"""What the scripted gaits do open loop from the stand: the table in training/README.md, generated.

  python -m scripts.scripted_gaits [--out docs/scripted_gaits]

Each gait's `ScriptedGait(task, steps_per_cycle, stride, lift)` (training/demos.py) runs 10 s from the nominal stand
through the training environment (the project's reward, the current physics), for three stride and lift settings.
Written: OUT/summary.json (per gait and setting: steps survived of the episode's, mean forward speed, return) and the
Markdown table training/README.md quotes (`tests/test_quoted_figures.py` holds the README to the summary).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from a1_core.layouts import Layout
from a1_core.tasks import GAITS, get_task

from training.demos import ScriptedGait
from training.env import A1LocomotionEnv

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = ((0.3, 0.5), (0.2, 0.5), (0.4, 0.6))  # (stride, lift) in rad


def open_loop(gait: str, stride: float, lift: float) -> dict[str, float | int]:
    """One 10 s episode of the scripted gait from the stand: steps survived, mean forward speed, return."""
    task = get_task(gait)
    env = A1LocomotionEnv(task, Layout.named(gait, phase=True), init_mode="key", seed=0)
    try:
        steps_per_cycle = int(round(env.estimator_config.gait_period * env.sim_config.control_rate_hz))
        script = ScriptedGait(task, steps_per_cycle, stride=stride, lift=lift)
        env.reset(seed=0, options={"pose": task.evaluation_case(0, "validation")[1]})
        total, distance, steps = 0.0, 0.0, 0
        for step in range(env.max_steps):
            action = env.bounds.to_action(script.joint_targets(step, env.estimator.states))
            _, reward, terminated, _, info = env.step(action)
            total += float(reward)
            distance += float(info["velocity"][0])
            steps += 1
            if terminated:
                break
        return {"steps": steps, "of": env.max_steps, "speed": distance / steps, "return": total}
    finally:
        env.close()


def cell(run: dict) -> str:
    if run["steps"] < run["of"]:
        return f"falls after {run['steps']} steps"
    return f"{run['speed']:.2f} m/s, return {run['return']:.0f}"


def table(summary: dict) -> str:
    header = " | ".join(f"stride {s}, lift {lift}" for s, lift in SETTINGS)
    lines = [f"| gait | {header} |", "| --- |" + " --- |" * len(SETTINGS)]
    for gait, runs in summary["gaits"].items():
        lines.append(f"| {gait} | " + " | ".join(cell(r) for r in runs) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "scripted_gaits")
    args = parser.parse_args()
    gaits: dict[str, list[dict]] = {}
    for gait in GAITS:
        gaits[gait] = [open_loop(gait, stride, lift) for stride, lift in SETTINGS]
        print(f"scripted_gaits: {gait}: " + "; ".join(cell(r) for r in gaits[gait]), flush=True)
    summary = {"settings": [list(s) for s in SETTINGS], "gaits": gaits}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(table(summary))


if __name__ == "__main__":
    main()
