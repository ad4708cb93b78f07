"""Figures and one self-contained HTML page for a finished (or partly finished) study."""

from __future__ import annotations

import html
import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
from a1_saliency import figures
from a1_saliency.report import STYLE, html_table, img_tag


def _fmt(value: Any, percent: bool = False) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{100 * value:.1f}%" if percent else f"{value:.3f}"
    return str(value)


def make_figures(summary: dict[str, Any], out: Path) -> dict[str, list[Path]]:
    fig_dir = out / "figures"
    made: dict[str, list[Path]] = {}
    scenarios = list(dict.fromkeys(c["scenario"] for c in summary["cells"]))
    for scenario in scenarios:
        cells = [c for c in summary["cells"] if c["scenario"] == scenario]
        names = [k for k in cells[0]["metrics"] if k.startswith("s_") or k == "overall"]
        results = {c["setting"]: {k: (v if v is not None else np.nan) for k, v in c["metrics"].items()} for c in cells}
        made[f"metrics_{scenario}"] = figures.metric_bars(
            results, names, fig_dir, f"metrics_{scenario}", f"Task metrics, scenario {scenario}"
        )
    for setting, imp in summary["importance"].items():
        per_state = {n: [run[n] for run in imp["per_run"].values()] for n in imp["states"]}
        made[f"importance_box_{setting}"] = figures.box_states(
            per_state, fig_dir, f"importance_box_{setting}", f"Relative importance over {imp['runs']} runs, {setting}"
        )
        made[f"importance_doughnut_{setting}"] = figures.doughnut(
            imp["relative_importance_mean"], fig_dir, f"importance_doughnut_{setting}", f"Mean importance, {setting}"
        )
    return made


def _dimension_boxes(out: Path, summary: dict[str, Any]) -> dict[str, list[Path]]:
    """Per-dimension importance box plots from the summary's per-run dimension importances."""
    made = {}
    for setting, imp in summary["importance"].items():
        groups = imp["dimension_groups"]
        ns = SimpleNamespace(names=list(groups), columns={k: np.array(v) for k, v in groups.items()})
        per_run = [np.array(d) for d in imp["dimension_per_run"]]
        stem = f"importance_dims_{setting}"
        made[stem] = figures.box_dimensions(per_run, ns, out / "figures", stem, f"Per-dimension share, {setting}")
    return made


def build_report(out: str | Path) -> Path:
    out = Path(out)
    summary_path = out / "summary.json"
    if not summary_path.exists():
        raise FileNotFoundError(f"{out} has no summary.json: run a1-bench run STUDY.yaml --out {out} first")
    summary = json.loads(summary_path.read_text())
    made = make_figures(summary, out)
    made.update(_dimension_boxes(out, summary))
    path_note = {
        "rollout": "the non-ROS path (simulator, estimator and policy in one process; equal to the lockstep graph "
        "to 1e-6 by the parity test)",
        "graph": "the lockstep node graph (separate processes over DDS), analysed from recorded bags",
    }[summary["path"]]
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>Study {html.escape(summary['study'])}</title>",
        f"<style>{STYLE}</style></head><body><h1>Study {html.escape(summary['study'])}</h1>",
        f"<p>{summary['runs']} runs through {html.escape(path_note)}. Open-loop settings always run on the "
        "non-ROS path.</p>",
        "<h2>Task performance</h2>",
    ]
    metric_names = sorted({k for c in summary["cells"] for k in c["metrics"] if k.startswith("s_") or k == "overall"})
    rows = [
        [c["setting"], c["scenario"], c["runs"], _fmt(c["success_rate"], True), c["falls"], _fmt(c.get("s_key"))]
        + [_fmt(c["metrics"].get(m)) for m in metric_names]
        for c in summary["cells"]
    ]
    header = ["setting", "scenario", "runs", "success", "falls", f"s_key vs {summary['baseline'] or '–'}"]
    parts.append(html_table(rows, header + metric_names))
    for key, paths in made.items():
        if key.startswith("metrics_"):
            parts.append(img_tag(next(p for p in paths if p.suffix == ".png")))
    if summary["importance"]:
        parts.append("<h2>Feedback-state importance</h2>")
        for setting, imp in summary["importance"].items():
            share = _fmt(imp["key_share"], True)
            phase = _fmt(imp["phase_share_mean"], True)
            if imp.get("phase_share_swing_mean") is not None:
                phase += (
                    f" (while a leg's reference is swing: {_fmt(imp['phase_share_swing_mean'], True)}, "
                    f"stance: {_fmt(imp['phase_share_stance_mean'], True)})"
                )
            parts.append(
                f"<h3>{html.escape(setting)}</h3><p>Key states (combined share {share} of the "
                f"{int(100 * imp['threshold'])}% threshold): {html.escape(', '.join(imp['key_states']))}. "
                f"Phase-vector share (feed-forward vs feedback): {phase}.</p>"
            )
            rows = [
                [
                    figures.pretty(n),
                    _fmt(imp["relative_importance_mean"][n], True),
                    _fmt(imp["relative_importance_std"][n], True),
                ]
                for n in sorted(imp["states"], key=lambda n: -imp["relative_importance_mean"][n])
            ]
            parts.append(html_table(rows, ["state", "mean", f"std over {imp['runs']} runs"]))
            for stem in (f"importance_box_{setting}", f"importance_doughnut_{setting}", f"importance_dims_{setting}"):
                if stem in made:
                    parts.append(img_tag(next(p for p in made[stem] if p.suffix == ".png")))
    parts.append(
        "<p class='note'>Numbers: summary.json, summary.csv, results.csv (one row per run), importance.csv; "
        "figures as PNG and SVG under figures/.</p></body></html>"
    )
    page = out / "report.html"
    page.write_text("\n".join(parts))
    return page
