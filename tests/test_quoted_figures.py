"""Figures quoted in prose agree with the committed files they come from (a README never drifts from its data)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_training_readme_quotes_the_reward_comparison_as_generated():
    summary = json.loads((ROOT / "docs/reward_comparison/summary.json").read_text())["policies"]
    walking, standing = summary["policies/trot_full"], summary["policies/stand_full"]
    text = (ROOT / "training/README.md").read_text()
    assert f"walking earns {walking['paper']['reward_per_step']:.2f} per step" in text
    assert f"against {standing['paper']['reward_per_step']:.2f} standing" in text
    assert f"the seeded {walking['paper']['forward_velocity']:.2f} m/s trot" in text
    order = sorted(summary, key=lambda k: -summary[k]["paper"]["reward_per_step"])
    assert order == ["policies/trot_full", "policies/scratch/trot_full", "policies/stand_full"]


def test_the_staged_from_scratch_run_readme_matches_its_log():
    folder = ROOT / "policies/scratch/trot_full"
    with open(folder / "log.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    text = (folder / "README.md").read_text()
    assert f"Progress when staged: {int(last['env_steps'])} of" in text
    assert f"forward speed {float(last['test_velocity']):.3f} m/s" in text


def test_training_readme_quotes_the_recorded_paper_recipe_throughput():
    bench = json.loads((ROOT / "bench/recorded/paper_recipe_throughput.json").read_text())
    text = " ".join((ROOT / "training/README.md").read_text().split())
    two, one, overlap = bench["learner_2_threads"], bench["learner_1_thread"], bench["overlap_1_thread"]
    assert f"runs {two['env_steps_per_s_end_to_end']:.1f} environment steps/s end to end" in text
    assert f"({one['env_steps_per_s_end_to_end']:.1f} with one)" in text
    assert f"`--overlap` {overlap['env_steps_per_s_end_to_end']:.1f} steps/s" in text
    assert f"{bench['end_to_end_ratio_overlap_vs_2_threads']:.2f}x the alternation" in text
    assert f"{overlap['hours_to_1M_steps']:.1f} h per 1M steps" in text
    assert f"{overlap['hours_to_2_5M_steps']:.2f} h for 2.5M" in text
    assert overlap["env_steps_per_s_end_to_end"] >= bench["goal_env_steps_per_s"]  # "meets the goal" stays true
