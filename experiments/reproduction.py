"""The reproduction page: this project's figures beside the paper's, from the shipped studies.

`a1-bench reproduce --out docs/reproduction` runs (or resumes) every study in REPRODUCTION_STUDIES
on the non-ROS path, then writes `index.html`, `reproduction.json` and, under `studies/`, each study's summary
and its runs' results.csv (the data every row follows from, committed with the page). Each row names where its
number comes from; a figure the project cannot produce yet says why instead of showing a number.
Three parts: the paper's figures as data (experiments/paper.py, paper_reference.yaml), the comparison as
pure functions (experiments/comparison.py) and the rendering (experiments/reproduction_page.py).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from experiments.backends import run_specs
from experiments.comparison import ROOT, circumstance_of, circumstance_rows, compare
from experiments.paper import PAPER, PAPER_KEY_STATES
from experiments.policy_files import load_policies
from experiments.reproduction_page import REPRODUCTION_STUDIES, write_page
from experiments.study import load_study
from experiments.summary import load_results, summarise, write_tables

__all__ = [
    "PAPER",
    "PAPER_KEY_STATES",
    "REPRODUCTION_STUDIES",
    "circumstance_of",
    "circumstance_rows",
    "compare",
    "load_policies",
]


def run_studies(
    studies_out: Path, workers: int | None, episodes: int | None, progress: bool, only: list[str] | None = None
) -> dict[str, dict]:
    summaries = {}
    for name in only or REPRODUCTION_STUDIES:
        study = load_study(ROOT / "studies" / f"{name}.yaml", ROOT)
        if episodes:
            study.episodes = episodes
        out = studies_out / name
        run_specs(study.expand(), out, "local", workers, progress=progress)
        records = load_results(study, out)
        summary = summarise(study, records)
        write_tables(summary, records, out)
        summaries[name] = summary
    return summaries


def reproduce(
    out: Path,
    studies_out: Path,
    workers: int | None = None,
    episodes: int | None = None,
    progress: bool = True,
    only: list[str] | None = None,
) -> Path:
    """Run (or resume) the page's studies, all of them or `only` these, and write the page from what ran."""
    summaries = run_studies(studies_out, workers, episodes, progress, only)
    policies = load_policies()
    page = write_page(compare(summaries, policies), summaries, policies, out, episodes)
    for name in summaries:  # each run's metrics beside its study's summary
        shutil.copy2(studies_out / name / "results.csv", out / "studies" / f"{name}.results.csv")
    return page


def rerender(out: Path) -> Path:
    """Write the page in OUT again from the study summaries committed under OUT/studies and today's policy files,
    without running a study: after a policy is restaged or evaluated again, its status row follows. Rows drawn
    from a study still describe the policies as the study ran them; rerun the study when those change."""
    summaries = {
        name: json.loads(path.read_text())
        for name in REPRODUCTION_STUDIES
        if (path := out / "studies" / f"{name}.json").is_file()
    }
    if not summaries:
        raise FileNotFoundError(f"{out / 'studies'} holds no study summary: run `a1-bench reproduce --out {out}` first")
    policies = load_policies()
    page = json.loads((out / "reproduction.json").read_text()) if (out / "reproduction.json").is_file() else {}
    return write_page(compare(summaries, policies), summaries, policies, out, page.get("episodes_override"))
