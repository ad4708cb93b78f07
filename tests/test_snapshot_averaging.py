"""The snapshot-averaging page compares a run's snapshots and their averages over the snapshots scored both ways,
and refuses scores that stopped at the first success."""

from __future__ import annotations

import json
import shutil
import sys

import pytest

from scripts import snapshot_averaging as page


def _scores(rows: list[tuple[str, int, int]], every: bool = True) -> dict:
    return {
        "every_snapshot": every,
        "episodes": 10,
        "split": "test",
        "evaluated": [{"snapshot": n, "env_steps": s, "successes": k, "episodes": 10} for n, s, k in rows],
    }


def _run(tmp_path, single, averaged, every=True, window=4):
    run = tmp_path / "trot_run"
    (run / f"averaged_{window}").mkdir(parents=True)
    (run / "first_success.json").write_text(json.dumps(_scores(single)))
    (run / f"averaged_{window}" / "first_success.json").write_text(json.dumps(_scores(averaged, every)))
    return run


def test_the_comparison_counts_only_snapshots_scored_both_ways(tmp_path):
    single = [("a", 100_000, 10), ("b", 200_000, 3), ("c", 300_000, 10), ("d", 400_000, 9), ("e", 500_000, 10)]
    averaged = [("c", 300_000, 10), ("d", 400_000, 10), ("e", 500_000, 8)]  # a window of 3 starts at c
    folder = page.add_run(_run(tmp_path, single, averaged, window=3), 3, tmp_path / "page")
    result = page.compare(folder)
    assert (result["snapshots"], result["from_steps"], result["to_steps"]) == (3, 300_000, 500_000)
    assert result["single"] == {
        "met_by": 2,
        "first_met_at_steps": 300_000,
        "mean_successes": 9.67,
        "at_least_80_percent": 3,
        "changes": 2,
    }
    assert result["averaged"]["met_by"] == 2 and result["averaged"]["changes"] == 1
    assert result["averaged"]["first_met_at_steps"] == 300_000
    assert (
        "| `trot_run_w3` | 3 | 10 | 3 (300k-500k) | 2 | 300k | 9.67 | 3 | 2 | 2 | 300k | 9.33 | 3 | 1 |"
        in page.table({"trot_run_w3": result})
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
    single = [("a", 100, 10), ("b", 200, 3), ("c", 300, 2), ("d", 400, 10), ("e", 500, 0)]
    run = _run(tmp_path, single, [("d", 400, 9), ("e", 500, 10)])
    out = tmp_path / "page"
    monkeypatch.setattr(sys, "argv", ["snapshot_averaging", "--add", str(run), "--out", str(out)])
    page.main()
    monkeypatch.setattr(sys, "argv", ["snapshot_averaging", "--out", str(out)])
    shutil.rmtree(run)
    page.main()  # again, from the page's own copies
    summary = json.loads((out / "summary.json").read_text())["runs"]["trot_run_w4"]
    assert summary["single"]["met_by"] == 1 and summary["averaged"]["met_by"] == 1
    assert page.table({"trot_run_w4": summary}) in (out / "README.md").read_text()
    assert (out / "successes.png").stat().st_size > 0


def test_scores_of_other_episodes_or_missing_averages_are_refused(tmp_path):
    single = [("a", 100, 10), ("b", 200, 3), ("c", 300, 2), ("d", 400, 10), ("e", 500, 0)]
    run = _run(tmp_path, single, [("e", 500, 10)])  # d's average is not scored
    with pytest.raises(SystemExit, match="1 averages .* not scored .first d"):
        page.add_run(run, 4, tmp_path / "page")
    scores = json.loads((run / "averaged_4" / "first_success.json").read_text())
    scores["episodes"] = 5
    (run / "averaged_4" / "first_success.json").write_text(json.dumps(scores))
    with pytest.raises(SystemExit, match="same --episodes"):
        page.add_run(run, 4, tmp_path / "page")
    assert not (tmp_path / "page").exists()
