"""The paper recipe's end-to-end training speed on this machine: environment steps per second and the
hours 1M environment steps take, with the learner on two threads against one (the baseline, in the same
run), with --overlap (updates beside the collection), and for the crossq and droq recipes (always overlapped;
droq at its publication's 20 critic updates per environment step).

Each configuration trains a real paper-recipe run for three 2000-step epochs (updates from the
second), so the figures include collection with the stochastic policy, the test episodes, replay
sampling and the epoch loop's idle hand-overs. Early policies fall within ~10 steps, so collection
here resets far more often than a trained gait's 250-step episodes do.
"""

from __future__ import annotations

import csv
import tempfile
from dataclasses import replace
from pathlib import Path

from training.recipes import recipe_config
from training.train import Trainer

EPOCH = 2000


def _measure(threads: int, overlap: bool = False, recipe: str = "paper") -> dict[str, float]:
    cfg = recipe_config(recipe, task="trot", states="full", seed=0, learner_threads=threads, epoch_overlap=overlap)
    cfg = replace(cfg, epoch_steps=EPOCH, start_steps=EPOCH, total_steps=3 * EPOCH, checkpoint_every=10**9)
    cfg = replace(cfg, test_episodes=4)  # the same test load for every recipe
    with tempfile.TemporaryDirectory() as folder:
        Trainer(cfg, Path(folder) / "run", "bench").run()
        with open(Path(folder) / "run" / "log.csv", newline="") as f:
            rows = list(csv.DictReader(f))
    learning = rows[1:]  # the first epoch only fills the buffer
    steps = sum(int(r["env_steps"]) - int(p["env_steps"]) for p, r in zip(rows, learning, strict=False))
    collect_s = sum(float(r["collect_s"]) for r in learning)  # with --overlap this includes the updates
    update_s = sum(float(r["update_s"]) for r in learning)
    end_to_end = steps / (collect_s + update_s)
    return {
        "env_steps_per_s_collecting": round(steps / collect_s, 1),
        "env_steps_per_s_end_to_end": round(end_to_end, 1),
        "hours_to_1M_steps": round(1e6 / end_to_end / 3600, 2),
        "hours_to_2_5M_steps": round(2.5e6 / end_to_end / 3600, 2),
    }


def paper_recipe() -> dict[str, object]:
    two, one, overlapped = _measure(2), _measure(1), _measure(1, overlap=True)
    crossq = _measure(1, overlap=True, recipe="crossq")
    droq = _measure(1, overlap=True, recipe="droq")
    return {
        "learner_2_threads": two,
        "learner_1_thread": one,
        "overlap_1_thread": overlapped,
        "crossq_overlap_1_thread": crossq,
        "droq_overlap_1_thread": droq,
        "end_to_end_ratio_droq_vs_paper_overlap": round(
            droq["env_steps_per_s_end_to_end"] / overlapped["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_crossq_vs_paper_overlap": round(
            crossq["env_steps_per_s_end_to_end"] / overlapped["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_2_vs_1_threads": round(
            two["env_steps_per_s_end_to_end"] / one["env_steps_per_s_end_to_end"], 2
        ),
        "end_to_end_ratio_overlap_vs_2_threads": round(
            overlapped["env_steps_per_s_end_to_end"] / two["env_steps_per_s_end_to_end"], 2
        ),
        "goal_env_steps_per_s": 140,
        "epoch_steps": EPOCH,
    }
