"""The learner comparison page is its summary rendered, and the summary is what the staged runs' own files say now
(a restaged run without a regenerated page fails here)."""

from __future__ import annotations

import json
from pathlib import Path

from scripts.recipe_comparison import render, summarize

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs/recipe_comparison"


def test_the_page_is_its_summary_rendered():
    summary = json.loads((PAGE / "summary.json").read_text())
    assert (PAGE / "README.md").read_text() == render(summary)


def test_the_summary_is_what_the_staged_runs_say(monkeypatch):
    monkeypatch.chdir(ROOT)  # the summary names the folders relative to the repository
    summary = json.loads((PAGE / "summary.json").read_text())
    for run in summary["runs"]:
        assert summarize(Path(run["folder"])) == run, run["folder"]
    assert {run["learner"] for run in summary["runs"]} >= {"SAC", "CrossQ"}
