"""Gather a study's run results into tables: per run, per setting and scenario, and importance per setting."""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
from a1_core.tasks import get_task
from a1_saliency import saliency as sal
from a1_saliency.metrics import extra_metrics, key_ratio, metric_names

from experiments.backends import result_path
from experiments.study import Study


def policy_task(policy: str | Path) -> str:
    return json.loads((Path(policy) / "policy.json").read_text())["task"]


def load_results(study: Study, out: Path) -> list[dict[str, Any]]:
    """The finished runs of this study (files of other studies in the folder are ignored)."""
    records = []
    for spec in study.expand():
        path = result_path(out, spec)
        if path.exists():
            records.append(json.loads(path.read_text()))
    return records


def _mean(values: list[float | None]) -> float | None:
    finite = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def summarise(study: Study, records: list[dict[str, Any]]) -> dict[str, Any]:
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in records:
        groups[(r["spec"]["setting"], r["spec"]["scenario"])].append(r)
    tasks = {s.name: policy_task(Path(study.root) / s.policy) for s in study.settings}  # absolute paths stay
    cells = []
    for setting in study.settings:
        for scenario in study.scenarios:
            runs = groups.get((setting.name, scenario.name), [])
            if not runs:
                continue
            task = tasks[setting.name]
            names = [*metric_names(task), "overall"]
            extras = list(extra_metrics(task))
            metrics = {n: _mean([r["result"]["metrics"].get(n) for r in runs]) for n in names + extras}
            cells.append(
                {
                    "setting": setting.name,
                    "scenario": scenario.name,
                    "task": task,
                    "runs": len(runs),
                    "successes": int(sum(r["result"]["success"] for r in runs)),
                    # each stricter reading every run recorded (a gait's heading_held; results from before it: none)
                    **{
                        f"successes_{flag}": int(sum(bool(r["result"]["stricter"][flag]) for r in runs))
                        for flag in runs[0]["result"].get("stricter", {})
                        if all(flag in r["result"].get("stricter", {}) for r in runs)
                    },
                    "success_rate": float(np.mean([r["result"]["success"] for r in runs])),
                    "falls": None
                    if get_task(task).kind_spec.starts_fallen
                    else int(sum(bool(r["result"]["fell"]) for r in runs)),
                    "metrics": metrics,
                    "path": runs[0]["spec"]["path"],
                }
            )
    if study.baseline:
        base = {c["scenario"]: c for c in cells if c["setting"] == study.baseline}
        for c in cells:
            ref = base.get(c["scenario"])
            if ref is not None and all(v is not None for v in ref["metrics"].values()):
                ratio = key_ratio(c["metrics"], ref["metrics"], c["task"])
                c["s_key"] = None if not np.isfinite(ratio) else ratio
                if ref["metrics"]["overall"]:
                    c["overall_ratio"] = c["metrics"]["overall"] / ref["metrics"]["overall"]
    importance = {}
    for setting in study.settings:
        runs = [r for r in records if r["spec"]["setting"] == setting.name and "saliency" in r["result"]]
        if not runs:
            continue
        names = list(runs[0]["result"]["saliency"]["relative_importance"])
        table = np.array([[r["result"]["saliency"]["relative_importance"][n] for n in names] for r in runs])
        mean = dict(zip(names, table.mean(0).tolist(), strict=True))
        key = sal.key_states(mean, study.threshold)
        phase = [r["result"]["saliency"]["phase_share"] for r in runs]
        phase_all = [r["result"]["saliency"].get("phase_share_all_dims_floor") for r in runs]
        by_contact = [r["result"]["saliency"].get("phase_share_by_contact") or {} for r in runs]
        history = [r["result"]["saliency"].get("history_shares") or {} for r in runs]
        importance[setting.name] = {
            "runs": len(runs),
            "states": names,
            "relative_importance_mean": mean,
            "relative_importance_std": dict(zip(names, table.std(0).tolist(), strict=True)),
            "per_run": {r["run_id"]: r["result"]["saliency"]["relative_importance"] for r in runs},
            "dimension_per_run": [r["result"]["saliency"]["dimension_importance"] for r in runs],
            "dimension_groups": runs[0]["result"]["saliency"]["dimension_groups"],
            "key_states": key,
            "key_share": float(sum(mean[n] for n in key)),
            "phase_share_mean": _mean(phase),
            # floor and scale over every input, phase included; None unless every run recorded it (a study resumed
            # across the change would otherwise average a subset)
            "phase_share_all_dims_floor_mean": _mean(phase_all) if None not in phase_all else None,
            "phase_share_swing_mean": _mean([b.get("swing") for b in by_contact]),
            "phase_share_stance_mean": _mean([b.get("stance") for b in by_contact]),
            # per sample ("0" current, "1", "2" past), for history layouts; empty without history
            "history_shares_mean": {k: _mean([h.get(k) for h in history]) for k in history[0]} if history[0] else {},
            "threshold": study.threshold,
        }
    return {
        "study": study.name,
        "path": study.path,
        "baseline": study.baseline,
        "cells": cells,
        "importance": importance,
        "runs": len(records),
    }


def write_tables(summary: dict[str, Any], records: list[dict[str, Any]], out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    metric_names = sorted({k for r in records for k in r["result"]["metrics"]})
    # a recovery episode starts fallen, so its runs record no fall and its table has no such column
    falls = any(r["result"]["fell"] is not None for r in records)
    with (out / "results.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        fell_column = ["fell"] if falls else []
        writer.writerow(
            ["run_id", "setting", "scenario", "episode", "path", "case", "success", *fell_column, *metric_names]
        )
        for r in sorted(records, key=lambda r: r["run_id"]):
            s, res = r["spec"], r["result"]
            writer.writerow(
                [
                    r["run_id"],
                    s["setting"],
                    s["scenario"],
                    s["episode"],
                    s["path"],
                    res["case"],
                    res["success"],
                    *([res["fell"]] if falls else []),
                    *[res["metrics"].get(m) for m in metric_names],
                ]
            )
    cell_metrics = sorted({k for c in summary["cells"] for k in c["metrics"]})
    with (out / "summary.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["setting", "scenario", "runs", "success_rate", "falls", "s_key", *cell_metrics])
        for c in summary["cells"]:
            writer.writerow(
                [
                    c["setting"],
                    c["scenario"],
                    c["runs"],
                    c["success_rate"],
                    c["falls"],
                    c.get("s_key"),
                    *[c["metrics"].get(m) for m in cell_metrics],
                ]
            )
    if summary["importance"]:
        with (out / "importance.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["setting", "state", "relative_importance_mean", "relative_importance_std", "key_state"])
            for name, imp in summary["importance"].items():
                for state in imp["states"]:
                    writer.writerow(
                        [
                            name,
                            state,
                            imp["relative_importance_mean"][state],
                            imp["relative_importance_std"][state],
                            state in imp["key_states"],
                        ]
                    )
    return [out / "summary.json", out / "results.csv", out / "summary.csv"]
