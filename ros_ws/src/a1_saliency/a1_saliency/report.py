"""One self-contained HTML page (figures embedded) from an analysis folder."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from a1_saliency.figures import pretty

STYLE = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ddd}table{border-collapse:collapse;margin:1em 0}
td,th{border:1px solid #ccc;padding:4px 10px;text-align:right}th{background:#f4f4f4}td:first-child{text-align:left}
img{max-width:100%;margin:0.5em 0}.note{color:#666;font-size:0.9em}
"""


def img_tag(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    kind = "gif" if path.suffix == ".gif" else "png"
    return f'<img alt="{html.escape(path.stem)}" src="data:image/{kind};base64,{data}">'


def html_table(rows: list[list[str]], header: list[str]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def build_report(folder: str | Path) -> Path:
    folder = Path(folder)
    analysis_path = folder / "analysis.json"
    metrics_path = folder / "metrics.json"
    if not analysis_path.exists() and not metrics_path.exists():
        raise FileNotFoundError(f"{folder} holds no analysis.json or metrics.json: run a1-saliency analyze first")
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>A1 saliency report</title>",
        f"<style>{STYLE}</style></head><body><h1>Sensory-feedback importance and task performance</h1>",
    ]
    figures = folder / "figures"
    if analysis_path.exists():
        analysis = json.loads(analysis_path.read_text())
        agg = analysis["aggregate"]
        parts.append(
            f"<p>Policy <code>{html.escape(analysis['policy'])}</code> (task {html.escape(analysis['task'])}),"
            f" {len(agg['bags'])} bag(s): {html.escape(', '.join(agg['bags']))}. Inputs: "
            f"{html.escape(analysis['input_source'])}.</p>"
        )
        parts.append("<h2>Relative importance</h2>")
        rows = [
            [
                pretty(n),
                f"{100 * agg['relative_importance_mean'][n]:.1f}%",
                f"{100 * agg['relative_importance_std'][n]:.1f}%",
            ]
            for n in agg["states"]
        ]
        parts.append(html_table(rows, ["state", "mean", "std over bags"]))
        parts.append(
            f"<p><b>Key states</b> (combined share &ge; {100 * agg['threshold']:.0f}%): "
            f"{html.escape(', '.join(pretty(n) for n in agg['key_states']))} "
            f"({100 * agg['key_share']:.1f}%).</p>"
        )
        phase = [b.get("phase_share") for b in analysis["bags"] if b.get("phase_share") is not None]
        if phase:
            parts.append(
                f"<p>Feed-forward (phase) share of all saliency: {100 * sum(phase) / len(phase):.1f}% "
                "(excluded from the ranking above).</p>"
            )
        for stem in ("doughnut", "box_states", "box_dimensions"):
            if (figures / f"{stem}.png").exists():
                parts.append(img_tag(figures / f"{stem}.png"))
        for bag in analysis["bags"]:
            name = bag["bag"]
            parts.append(
                f"<h2>Bag {html.escape(name)}</h2><p>{bag['steps']} policy steps, key states "
                f"{html.escape(', '.join(pretty(n) for n in bag['key_states']))}.</p>"
            )
            if (figures / f"episode_{name}.gif").exists():
                parts.append(
                    "<p>The episode (drawn from the recorded base pose and joint angles) beside the share of "
                    "saliency of each state over time; the cursor marks the instant shown.</p>"
                )
                parts.append(img_tag(figures / f"episode_{name}.gif"))
            for stem in (f"saliency_map_{name}", f"over_time_{name}", f"correlation_{name}"):
                if (figures / f"{stem}.png").exists():
                    parts.append(img_tag(figures / f"{stem}.png"))
    if metrics_path.exists():
        metrics = json.loads(metrics_path.read_text())
        parts.append("<h2>Task metrics</h2>")
        names = metrics["metric_names"]
        rows = [[bag, *(f"{values[n]:.3f}" for n in [*names, "overall"])] for bag, values in metrics["bags"].items()]
        parts.append(html_table(rows, ["bag", *names, "overall"]))
        if metrics.get("s_key") is not None:
            parts.append(f"<p>s_key against {html.escape(metrics['baseline'])}: {metrics['s_key']:.3f}</p>")
        if (figures / "metrics.png").exists():
            parts.append(img_tag(figures / "metrics.png"))
    parts.append(
        "<p class='note'>Saliency: integrated gradients (25-point right Riemann sum, zero baseline) of "
        "tanh(mean) summed over the 12 outputs, thresholded at its mean and normalised (Yu et al., "
        "Nature Machine Intelligence 2023). Made by a1-saliency.</p></body></html>"
    )
    out = folder / "report.html"
    out.write_text("\n".join(parts))
    return out
