"""Evaluate every shipped policy whose eval.json predates the held-out split, as `a1-train evaluate` does now.

`python -m scripts.refresh_seeded_evaluations [--only seeded/trot_full ...]`: for each policy folder whose
eval.json has no "split" (written on the physics it was trained on, from the validation starts, s_v and s_psi in
the initial heading), the old file is kept as `eval_at_training.json` and `eval.json` is written anew: the
held-out test starts, the current physics, the heading frame, as many episodes and random drops as before. The
README gets the new evaluation line with a per-episode summary on top, and its older figures are labelled as
being from training time (nothing in them is rewritten).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from a1_core.tasks import for_kind, get_task
from a1_saliency.metrics import extra_metrics

from scripts.ship_policy import evaluation_line
from training.evaluate import evaluate

ROOT = Path(__file__).resolve().parents[1]
AT_TRAINING = "eval_at_training.json"
THEN = {  # what the older file held
    "gait": "At training time (`{file}`: the physics then, the validation starts, s_v and s_psi in the initial "
    "heading; the figures in the rest of this README are from then): ",
    "recovery": "Before the evaluation recorded its split (`{file}`: the same test poses and random drops on the "
    "same physics, the same figures): ",
}


def per_episode(result: dict) -> str:
    """One sentence over the cases: speeds, heading errors and falls for gaits; stand times for recovery."""
    cases = result["cases"]
    if "time_to_stand" in extra_metrics(result["task"]):
        stand = [c["metrics"]["time_to_stand"] for c in cases]
        times = ", ".join(
            f"{c['case']} {'did not stand' if math.isnan(t) else f'{t:.2f} s'}"
            for c, t in zip(cases, stand, strict=True)
        )
        text = f"Per test pose: {times}."
        drops = result.get("random_drops")
        if drops:
            text += f" From {drops['episodes']} random drops (seed {drops['seed']}) it stood in {drops['successes']}."
        return text
    speeds = [c["metrics"]["mean_forward_velocity"] for c in cases]
    headings = [c["metrics"]["heading_error_deg"] for c in cases]
    falls = sum(bool(c.get("fell")) for c in cases)
    return (
        f"Per episode on the held-out test starts: {min(speeds):.2f}-{max(speeds):.2f} m/s, heading error "
        f"{min(headings):.1f}-{max(headings):.1f} deg, {falls} of {len(cases)} fell."
    )


def refresh(name: str) -> str:
    folder = ROOT / "policies" / name
    before = json.loads((folder / "eval.json").read_text())
    if "split" in before:
        return f"{name}: already on the held-out split"
    drops = (before.get("random_drops") or {}).get("episodes", 0)
    result = evaluate(folder, episodes=before["episodes"], drops=drops)
    result["policy"] = f"policies/{name}"
    readme = folder / "README.md"
    text = readme.read_text()
    old_line, new_line = evaluation_line(name, before), evaluation_line(name, result)
    if new_line not in text:  # (present: a refresh stopped after the README; the seeded evaluation repeats it)
        if old_line not in text:
            raise SystemExit(f"{readme}: its evaluation line does not quote eval.json; fix the README first")
        then = for_kind(THEN, get_task(result["task"]), "scripts.refresh_seeded_evaluations.THEN").format(
            file=AT_TRAINING
        )
        then += old_line.partition("): ")[2]
        text = text.replace(old_line, f"{new_line}\n\n{per_episode(result)}\n\n{then}")
    (folder / AT_TRAINING).write_text(json.dumps(before, indent=2) + "\n")
    readme.write_text(text)
    (folder / "eval.json").write_text(json.dumps(result, indent=2) + "\n")  # last: eval.json marks it done
    return f"{name}: {before['successes']}/{before['episodes']} then, {result['successes']}/{result['episodes']} now"


def main() -> None:
    parser = argparse.ArgumentParser(prog="scripts.refresh_seeded_evaluations")
    parser.add_argument("--only", nargs="*", help="policy names under policies/ (default: every one)")
    args = parser.parse_args()
    names = args.only or sorted(
        p.parent.relative_to(ROOT / "policies").as_posix() for p in ROOT.glob("policies/*/*/eval.json")
    )
    for i, name in enumerate(names, 1):
        print(f"[{i}/{len(names)}] {refresh(name)}", flush=True)


if __name__ == "__main__":
    main()
