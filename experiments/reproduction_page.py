"""The reproduction page: the comparison's rows, the shipped policies and the circumstances as HTML and JSON."""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

from a1_saliency.report import STYLE, html_table

from experiments.comparison import (
    ROOT,
    circumstance_rows,
    pct,
    policy_status,
    training_method_rows,
    why_notes,
)
from experiments.paper import PAPER
from experiments.policy_files import Policies, policy_key, read_policy
from experiments.study import Study, load_study

REPRODUCTION_STUDIES = (  # the from-scratch family's first (the paper's comparisons), then the seeded family's
    "scratch_trot_importance",
    "scratch_recovery_importance",
    "scratch_trot_robustness",
    "scratch_recovery_robustness",
    "trot_importance",
    "recovery_importance",
    "trot_robustness",
    "recovery_robustness",
    "trot_circumstances",
    "bound_importance",
    "bound_robustness",
    "trot_training_method",
)


def _circumstance_table(rows: list[dict[str, Any]]) -> str:
    def history(row: dict[str, Any]) -> str:
        shares = row["history_shares"]
        return "–" if not shares else " / ".join(pct(shares[k]) for k in sorted(shares))

    return html_table(
        [
            [
                r["setting"],
                r["circumstance"],
                r["successes"],
                "–" if r["forward_velocity"] is None else f"{r['forward_velocity']:.2f} m/s",
                f"{r['key_states']} ({pct(r['key_share'])})",
                f"{pct(r['phase_share'])} (swing {pct(r['phase_share_swing'])}, stance {pct(r['phase_share_stance'])})",
                history(r),
            ]
            for r in rows
        ],
        [
            "setting",
            "training circumstance",
            "successful episodes",
            "forward velocity",
            "key states (share)",
            "phase share",
            "history: now / 0.16 s / 0.32 s",
        ],
    )


def _with_settings(policies: Policies, study: Study) -> Policies:
    """`policies` and the study's own policy folders (a setting may name a run folder outside policies/)."""
    folders = [Path(study.root) / s.policy for s in study.settings if s.policy]
    return policies | {policy_key(f): read_policy(f) for f in folders if policy_key(f) not in policies and f.is_dir()}


def write_page(
    rows: list[dict[str, Any]],
    summaries: dict[str, dict],
    policies: Policies,
    out: Path,
    episodes: int | None = None,
) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    # the page's data, committed beside it: every row follows from these summaries (and the policies' eval.json)
    studies_dir = out / "studies"
    studies_dir.mkdir(exist_ok=True)
    for stale in studies_dir.iterdir():  # a study's summary and results.csv, both named by the study
        if stale.name.split(".")[0] not in summaries:
            stale.unlink()
    for name, summary in summaries.items():
        (studies_dir / f"{name}.json").write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    status = policy_status(policies)
    circumstances, methods = [], []
    if "trot_circumstances" in summaries:
        study = load_study(ROOT / "studies" / "trot_circumstances.yaml", ROOT)
        circumstances = circumstance_rows(summaries["trot_circumstances"], study, _with_settings(policies, study))
    if "trot_training_method" in summaries:
        study = load_study(ROOT / "studies" / "trot_training_method.yaml", ROOT)
        methods = training_method_rows(summaries["trot_training_method"], study, _with_settings(policies, study))
    (out / "reproduction.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "circumstances": circumstances,
                "training_methods": methods,
                "policies": status,
                "paper": PAPER,
                "studies": list(summaries),
                "studies_not_run": [s for s in REPRODUCTION_STUDIES if s not in summaries],
                "episodes_override": episodes,  # a quick look's episodes per setting (None: each study's own)
            },
            indent=2,
        )
        + "\n"
    )
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>Reproduction</title>",
        f"<style>{STYLE}</style></head><body>",
        "<h1>Reproduction of Yu, Yang et al. (2023) with this project's policies</h1>",
        "<p>Regenerate with <code>make reproduce</code> (runs the studies in "
        + html.escape(", ".join(f"studies/{s}.yaml" for s in REPRODUCTION_STUDIES))
        + " on the non-ROS path, which the parity test shows equal to the lockstep node graph). The paper's "
        "conclusions rest on policies that walk and stand up; where this project's policies do not yet, "
        "their importance figures describe a different behaviour and are not a reproduction.</p>",
        *(
            [
                "<p><b>A partial page</b>: it ran "
                + html.escape(", ".join(summaries))
                + "; not run for it: "
                + html.escape(", ".join(missing))
                + ". Their rows are left out, not shown as unmeasured.</p>"
            ]
            if (missing := [s for s in REPRODUCTION_STUDIES if s not in summaries])
            else []
        ),
        "<h2>Shipped policies</h2>",
        html_table(
            [
                [
                    r["policy"],
                    f"{r.get('training', 'SAC')}, {r.get('env_steps') or '?'} steps",
                    r["successes"],
                    f"{r['overall']:.3f}",
                    "–" if r["forward_velocity"] is None else f"{r['forward_velocity']:.3f} m/s",
                ]
                for r in status
            ],
            ["policy", "training", "successful test episodes", "overall", "mean forward velocity"],
        ),
        *(f"<p>{html.escape(n)}</p>" for n in why_notes(status, episodes)),
        "<h2>Figures beside the paper's</h2>",
        "<p>The paper's policies were all trained by SAC from scratch, so its comparisons are made with the "
        "from-scratch family; the demonstration-seeded family follows in rows of its own, to show how the training "
        "method changes which feedback a policy relies on. s_key is the paper's: the mean over the task's five "
        "metrics of the key-state policy's value over the full-state one's; the ratio of overall scores is an "
        "extra, labelled as such.</p>",
        html_table(
            [[r["training"], r["figure"], r["paper"], r["project"], r.get("difference", "–")] for r in rows],
            ["policies", "figure", "paper", "this project", "difference"],
        ),
        *(
            [
                "<h2>Do the training method and the learner change what a policy relies on? (trot)</h2>",
                "<p>From studies/trot_training_method.yaml: the demonstration-seeded full-state trot beside the "
                "from-scratch ones, SAC with the paper's recipe and CrossQ, analysed on flat ground from the stand. "
                "One policy per method, so a difference is between two policies, not yet between two methods. The "
                "paper has no such comparison: all its policies were trained by SAC from scratch.</p>",
                html_table(
                    [
                        [
                            r["policy"],
                            r["training"],
                            r["successes"],
                            "–" if r["forward_velocity"] is None else f"{r['forward_velocity']:.2f} m/s",
                            f"{r['key_states']} ({pct(r['key_share'])})",
                            pct(r["phase_share"]),
                        ]
                        for r in methods
                    ],
                    [
                        "policy",
                        "training",
                        "successful episodes",
                        "forward velocity",
                        "key states (share)",
                        "phase share",
                    ],
                ),
            ]
            if methods
            else []
        ),
        *(
            [
                "<h2>Circumstances: trot, full state, one training variant each</h2>",
                "<p>From studies/trot_circumstances.yaml: each policy was trained with the shipped trot recipe and "
                "one change, and analysed on flat ground from the stand. History shares are the saliency carried "
                "by the current sample and the past ones.</p>",
                _circumstance_table(circumstances),
            ]
            if circumstances
            else []
        ),
        "</body></html>",
    ]
    page = out / "index.html"
    page.write_text("\n".join(parts))
    return page
