"""`a1-train first-success` reports the first snapshot, in step order, that meets the criterion on every test start,
and evaluates none after it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from training.first_success import first_success

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _snapshot(run: Path, source: str, steps: int, hours: float) -> None:
    folder = run / "snapshots" / f"{steps:08d}"
    shutil.copytree(ROOT / source, folder, ignore=shutil.ignore_patterns("*.json", "*.md", "*.png", "*.pt", "*.csv"))
    meta = json.loads((ROOT / source / "policy.json").read_text())
    meta["produced_by"] = {"env_steps": steps, "wall_time_s": hours * 3600}
    (folder / "policy.json").write_text(json.dumps(meta))


def test_the_first_walking_snapshot_is_reported_and_later_ones_are_not_evaluated(tmp_path):
    stand, walk = "policies/stand_full", "policies/scratch/trot_full_sigma05"  # a standing trot net fails the criterion
    _snapshot(tmp_path, stand, 100, 0.5)
    _snapshot(tmp_path, walk, 200, 1.0)
    _snapshot(tmp_path, stand, 300, 1.5)
    summary = first_success(tmp_path, episodes=2)
    assert [r["env_steps"] for r in summary["evaluated"]] == [100, 200]
    assert summary["evaluated"][0]["successes"] == 0
    assert summary["first_success"]["env_steps"] == 200 and summary["first_success"]["wall_time_h"] == 1.0
    assert json.loads((tmp_path / "first_success.json").read_text()) == summary
    assert first_success(tmp_path, episodes=2, from_steps=250)["first_success"] is None  # only the standing one left
    every = first_success(tmp_path, episodes=2, every=True)  # --all: the snapshots after the first success too
    assert [r["env_steps"] for r in every["evaluated"]] == [100, 200, 300] and every["met_by"] == 1
    assert every["first_success"]["env_steps"] == 200


def test_a_run_checked_again_evaluates_only_its_new_snapshots(tmp_path, monkeypatch):
    from training import first_success as module

    _snapshot(tmp_path, "policies/stand_full", 100, 0.5)
    assert first_success(tmp_path, episodes=2)["first_success"] is None
    _snapshot(tmp_path, "policies/scratch/trot_full_sigma05", 200, 1.0)
    evaluated: list[str] = []
    real = module.evaluate
    monkeypatch.setattr(module, "evaluate", lambda folder, n: evaluated.append(folder.name) or real(folder, n))
    summary = first_success(tmp_path, episodes=2)
    assert evaluated == ["00000200"] and [r["env_steps"] for r in summary["evaluated"]] == [100, 200]
    assert summary["first_success"]["env_steps"] == 200
    evaluated.clear()
    assert first_success(tmp_path, episodes=2)["first_success"]["env_steps"] == 200 and not evaluated
    first_success(tmp_path, episodes=3)  # another number of episodes: everything again
    assert evaluated == ["00000100", "00000200"]


def test_a_report_from_before_the_heading_count_is_evaluated_again_and_the_stricter_first_is_reported(tmp_path):
    """The trot criterion reads the mean velocity's direction; the stricter count also bounds the base's yaw. On the
    first two test starts the full-state trot from scratch meets the criterion and turns 18-23 deg, the seeded
    key-state trot meets it within 11 deg: the criterion's first is the former, the stricter first the latter. A
    report written before the count existed holds no such figure, so its rows are not reused for it."""
    from training import first_success as module

    _snapshot(tmp_path, "policies/scratch/trot_full_sigma05", 100, 0.5)
    _snapshot(tmp_path, "policies/seeded/trot_key", 200, 1.0)
    summary = first_success(tmp_path, episodes=2, every=True)
    turning, straight = summary["evaluated"]
    assert (turning["successes"], turning["successes_heading_held"]) == (2, 0)
    assert (straight["successes"], straight["successes_heading_held"]) == (2, 2)
    assert summary["first_success"]["env_steps"] == 100
    stricter = summary["stricter"]["successes_heading_held"]
    assert stricter["first"]["env_steps"] == 200 and stricter["met_by"] == 1 and stricter["unmeasured"] == 0
    for row in summary["evaluated"]:  # as written before session 28
        del row["successes_heading_held"]
    del summary["stricter"]
    (tmp_path / "first_success.json").write_text(json.dumps(summary))
    assert module._earlier_rows(tmp_path, 2, 0) == {}
    again = first_success(tmp_path, episodes=2, every=True)
    assert [r["successes_heading_held"] for r in again["evaluated"]] == [0, 2]
