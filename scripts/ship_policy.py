"""Copy a training run's policy into policies/<name>/ with its evaluation, log and how it was made.

  python -m scripts.ship_policy runs/trot_full_s0 trot_full
Evaluates the run's `selected/` (what `a1-train select` chose among the snapshots, if it ran), `best/` and
`policy/` (latest) folders on the validation starts and ships the one with the most successes, then the higher
overall score, with eval.json (its evaluation on the test starts, which chose nothing), the learning curve, the
CSV log, a light training state to continue from, and a README that gives the exact command, steps and wall time.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import torch

from training.evaluate import evaluate, ranking
from training.run_state import LIGHT_KEYS

ROOT = Path(__file__).resolve().parents[1]


def evaluation_line(name: str, result: dict) -> str:
    """The README sentence that quotes a policy's eval.json (tests/test_quoted_figures.py holds every README to it)."""
    metrics = ", ".join(f"{k} {v:.3f}" for k, v in result["mean_metrics"].items())
    # evaluations since the held-out split say which starts they used (older ones: the validation starts)
    starts = f" ({result['split']} starts, {result['distinct_starts']} distinct)" if "split" in result else ""
    # a gait's evaluation since session 28: those that also keep the base within 15 deg of the start heading
    held = result.get("successes_heading_held")
    also = "" if held is None else f" ({held}/{result['episodes']} also hold their heading)"
    return (
        f"Evaluation (`a1-train evaluate policies/{name}`, written to `eval.json`): "
        f"{result['successes']}/{result['episodes']} episodes{starts} meet the success criterion{also}; "
        f"mean metrics {metrics}."
    )


# what this script evaluated on when it shipped the seeded family (before session 10 split the starts in two)
SEEDED_STARTS = {
    "gait": "the starts of the time (the nominal stand, joints perturbed: today's validation starts)",
    "recovery": "its three poses on the back and sides (today's test starts: recovery had no others until session 17)",
}


def shipping_line(name: str, chosen: str, stopped: int, starts: str = "the validation starts") -> str:
    """The README sentence that says how the shipped folder was chosen (on which starts) and where the run stopped."""
    ship = f"`python -m scripts.ship_policy RUN {name}`"
    how = (
        f"Chosen by `a1-train select RUN` (which made `selected/` from the run's snapshots) and {ship}"
        if chosen == "selected"
        else f"Chosen and shipped by {ship}"
    )
    return (
        f"{how} (RUN: the run folder); the script evaluates the run's `selected/`, `best/` and `policy/` on {starts} "
        f"and ships the one with the most successes, then the higher overall score: here `{chosen}/`. The run "
        f"stopped at {stopped} environment steps."
    )


def light_state(run: Path, out: Path) -> None:
    if (run / "state_light.pt").exists():
        shutil.copy(run / "state_light.pt", out)
        return
    state = torch.load(run / "state.pt", weights_only=True)
    torch.save({k: state[k] for k in LIGHT_KEYS if k in state}, out)


def _state_steps(path: Path) -> int:
    return int(torch.load(path, weights_only=True)["counters"][0])


def main(run_dir: str, name: str) -> None:
    run = Path(run_dir)
    candidates = {}
    for sub in ("selected", "best", "policy"):
        if (run / sub / "policy.json").exists():
            candidates[sub] = evaluate(run / sub, split="validation")  # chosen on validation starts
    chosen = max(candidates, key=lambda k: ranking(candidates[k]))
    target = ROOT / "policies" / name
    shutil.rmtree(target, ignore_errors=True)
    shutil.copytree(run / chosen, target)
    result = evaluate(target)  # reported on the test starts, which chose nothing
    result["policy"] = f"policies/{name}"
    (target / "eval.json").write_text(json.dumps(result, indent=2) + "\n")
    for file in ("learning_curve.png", "log.csv", "config.json"):
        if (run / file).exists():
            shutil.copy(run / file, target / file)
    light_state(run, target / "training_state.pt")
    meta = json.loads((target / "policy.json").read_text())
    made = meta["produced_by"]
    m = result["mean_metrics"]
    lines = [
        f"# {name}",
        "",
        f"Task `{meta['task']}`, inputs {', '.join(meta['layout']['states'])}"
        + (" + phase" if meta["layout"]["phase"] else "")
        + f" ({meta['layout']['size']} values).",
        "",
        "Made by:",
        "",
        "```bash",
        made["command"],
        "```",
        "",
        f"The `{chosen}/` policy of that run, at {made['env_steps']} environment steps "
        f"({made['updates']} SAC updates), "
        f"{made['wall_time_s'] / 3600:.2f} h of wall time on the 2-core development machine (wall time "
        "counts whatever else ran there), git commit " + str(made.get("git_commit")) + ".",
        "",
        shipping_line(name, chosen, _state_steps(target / "training_state.pt")),
        "",
        f"Continue the run from its latest state ({_state_steps(target / 'training_state.pt')} environment steps; "
        "the replay buffer is refilled):",
        "",
        "```bash",
        made["command"] + f" --resume-from policies/{name}/training_state.pt",
        "```",
        "",
        evaluation_line(name, result),
        "",
        "![learning curve](learning_curve.png)",
        "",
    ]
    (target / "README.md").write_text("\n".join(lines))
    print(
        f"shipped {run / chosen} as {target}: {result['successes']}/{result['episodes']} successes, "
        f"overall {m['overall']:.3f}"
    )


if __name__ == "__main__":
    main(*sys.argv[1:3])
