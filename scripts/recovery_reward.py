"""Does the recipe's recovery reward prefer standing to the crouch the key-state runs end in?

  python -m scripts.recovery_reward [--out docs/recovery_key_feedback/reward]

The key-state recovery runs from scratch turn upright and stay low (docs/recovery_key_feedback/). If the crouch
earned as much as standing, the recipe would have no reason to leave it; if standing earns more, the runs are stuck
in a local optimum of a reward that asks for the right thing. Each policy runs the recovery task's validation
starts deterministically in the training environment with the paper reward (scripts/start_rollouts.py), so every
figure is that reward's own per-step value (before its 0.1 replay scale), by term, over the last seconds where
the behaviour has settled. Written: summary.json and the README table, rendered from it (`render`; a test holds
the committed README to it).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from scripts.generated_table import write_table
from scripts.start_rollouts import deterministic_validation_episodes
from training.rewards import PAPER_RECOVERY_WEIGHTS, feet_in_heading_frame

ROOT = Path(__file__).resolve().parents[1]
# folder -> what it is: two that stand (the full state; a key-state network fitted to it), two that crouch
POLICIES = {
    "policies/scratch/recovery_full": "full state, SAC from scratch: stands",
    "docs/recovery_key_feedback/distilled/policy": "key states, fitted to the full-state policy (DAgger): stands",
    "policies/scratch/recovery_key_full_critics": "key states, SAC from scratch, critics on the full state",
    "policies/scratch/recovery_key": "key states, SAC from scratch",
}
EPISODES = 3
SETTLED_FROM = 5.0  # s: the behaviour a policy ends in, after the stand-up (the criterion asks for it within 3 s)
TERMS = (*PAPER_RECOVERY_WEIGHTS, "feet_down", "not_fallen")


def score(folder: str) -> dict[str, Any]:
    """The paper reward per step over each episode and over its settled part, each term's settled mean, how
    many feet are down once settled, and where the base and feet end (height; the feet's distance from the
    midline, which the foot-placement term asks to be 0.13 m)."""
    meta, runs = deterministic_validation_episodes(str(ROOT / folder), "paper", EPISODES)
    first = round(SETTLED_FROM * meta.estimator.control_rate_hz)  # the first settled step
    settled = [step for run in runs for step in run[first:]]
    heights = [float(run[-1][1]["truth"].base_position[2]) for run in runs]
    feet = [feet_in_heading_frame(run[-1][1]["truth"]) for run in runs]  # where the feet end: the placement input
    return {
        "reward_per_step": float(np.mean([r for run in runs for r, _ in run])),
        "settled_reward_per_step": float(np.mean([r for r, _ in settled])),
        "settled_terms": {name: float(np.mean([info["terms"][name] for _, info in settled])) for name in TERMS},
        "final_height_m": float(np.mean(heights)),
        "final_heights_m": heights,
        "settled_feet_in_contact": float(np.mean([np.count_nonzero(i["truth"].foot_contacts) for _, i in settled])),
        "final_foot_abs_y_m": float(np.mean([np.abs(f[:, 1]).mean() for f in feet])),
    }


def render(summary: dict) -> str:
    names = list(TERMS)
    after = f"after {summary['settled_from_s']:g} s"
    heads = [
        "policy",
        "what",
        "final height (m, mean of the starts)",
        f"feet down {after} (mean)",
        "feet's distance from the midline at the end (m, mean)",
        "reward / step, whole episode",
        f"reward / step {after}",
        *(f"{n} {after}" for n in names),
    ]
    rows = [
        "| " + " | ".join(heads) + " |",
        "| --- | --- | --- | --- | --- | --- | --- | " + " | ".join("---" for _ in names) + " |",
    ]
    for folder, r in summary["policies"].items():
        terms = r["settled_terms"]
        rows.append(
            f"| `{folder}` | {r['what']} | {r['final_height_m']:.3f} | {r['settled_feet_in_contact']:.2f} | "
            f"{r['final_foot_abs_y_m']:.3f} | {r['reward_per_step']:.2f} | "
            f"{r['settled_reward_per_step']:.2f} | " + " | ".join(f"{terms[n]:.3f}" for n in names) + " |"
        )
    return "\n".join(rows) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs/recovery_key_feedback/reward")
    args = parser.parse_args()
    torch.set_num_threads(1)
    policies = {}
    for folder, what in POLICIES.items():
        print(f"recovery_reward: {folder}", flush=True)
        policies[folder] = {"what": what, **score(folder)}
    summary = {"episodes": EPISODES, "starts": "validation", "settled_from_s": SETTLED_FROM, "policies": policies}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    write_table(args.out / "README.md", render(summary))
    print(render(summary))


if __name__ == "__main__":
    main()
