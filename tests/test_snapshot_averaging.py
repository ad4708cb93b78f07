"""The snapshot-averaging page compares a run's snapshots and their averages over the snapshots scored both ways,
and refuses scores that stopped at the first success."""

from __future__ import annotations

import json
import sys

import pytest

from scripts import snapshot_averaging as page


def _scores(rows: list[tuple[str, int, int]], every: bool = True) -> dict:
    return {
        "every_snapshot": every,
        "evaluated": [{"snapshot": n, "env_steps": s, "successes": k, "episodes": 10} for n, s, k in rows],
    }


def _run(tmp_path, single, averaged, every=True):
    run = tmp_path / "trot_run"
    (run / "averaged_4").mkdir(parents=True)
    (run / "first_success.json").write_text(json.dumps(_scores(single)))
    (run / "averaged_4" / "first_success.json").write_text(json.dumps(_scores(averaged, every)))
    return run


def test_the_comparison_counts_only_snapshots_scored_both_ways(tmp_path):
    single = [("a", 100_000, 10), ("b", 200_000, 3), ("c", 300_000, 10), ("d", 400_000, 9), ("e", 500_000, 10)]
    averaged = [("c", 300_000, 10), ("d", 400_000, 10), ("e", 500_000, 8)]  # the first averages need 3 snapshots before
    folder = page.add_run(_run(tmp_path, single, averaged), 4, tmp_path / "page")
    result = page.compare(folder)
    assert (result["snapshots"], result["from_steps"], result["to_steps"]) == (3, 300_000, 500_000)
    assert result["single"] == {
        "met_by": 2,
        "first_met_at_steps": 300_000,
        "mean_successes": 9.67,
        "at_least_8": 3,
        "changes": 2,
    }
    assert result["averaged"]["met_by"] == 2 and result["averaged"]["changes"] == 1
    assert result["averaged"]["first_met_at_steps"] == 300_000
    assert "| `trot_run` | 4 | 3 (300k-500k) | 2 | 300k | 9.67 | 3 | 2 | 2 | 300k | 9.33 | 3 | 1 |" in page.table(
        {"trot_run": result}
    )


def test_scores_that_stopped_at_the_first_success_are_refused_and_nothing_is_copied(tmp_path):
    run = _run(tmp_path, [("a", 100, 10)], [("a", 100, 10)], every=False)
    with pytest.raises(SystemExit, match="--all"):
        page.add_run(run, 4, tmp_path / "page")
    assert not (tmp_path / "page").exists()


def test_a_missing_average_names_the_command_that_makes_it(tmp_path):
    run = _run(tmp_path, [("a", 100, 10)], [("a", 100, 10)])
    (run / "averaged_4" / "first_success.json").unlink()
    with pytest.raises(SystemExit, match="a1-train average .* --window 4"):
        page.add_run(run, 4, tmp_path / "page")


def test_the_page_is_written_from_the_files_it_holds(tmp_path, monkeypatch):
    run = _run(tmp_path, [("a", 100, 10), ("b", 200, 0)], [("a", 100, 9), ("b", 200, 10)])
    out = tmp_path / "page"
    monkeypatch.setattr(sys, "argv", ["snapshot_averaging", "--add", str(run), "--out", str(out)])
    page.main()
    monkeypatch.setattr(sys, "argv", ["snapshot_averaging", "--out", str(out)])
    page.main()  # again, without the run folder's help
    summary = json.loads((out / "summary.json").read_text())["runs"]["trot_run"]
    assert summary["single"]["met_by"] == 1 and summary["averaged"]["met_by"] == 1
    assert page.table({"trot_run": summary}) in (out / "README.md").read_text()
    assert (out / "successes.png").stat().st_size > 0
