"""Which missing feedback keeps the key-state recovery from standing up: the paper recipe from scratch on the key
states (joint position, gravity vector) with one more state each, against the key and full states; and a
key-state network fitted to the full-state policy (scripts/recovery_key_distill.py), which asks whether the key
states can carry the skill at all.

  python -m scripts.recovery_feedback --out docs/recovery_key_feedback

Reads each run's committed log.csv and the evaluation of its best/ policy (`a1-train evaluate --random-drops 20`,
eval.json) and writes `summary.json`, `learning_curves.png` and a README table rendered from the summary alone
(`render`, which a test holds the committed README to).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib

from scripts.generated_table import page_folder, save_figure, write_page

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs/recovery_key_feedback"
# the key state's run to 1.2M steps: its best validation return is one the key state alone never passed
KEY_RUN_LOG = ROOT / "policies/scratch/recovery_key/log.csv"
DISTILLED = DOCS / "distilled"  # scripts/recovery_key_distill.py's output
SALIENCY = ROOT / "docs/reproduction/studies/scratch_recovery_importance.json"
# run name -> (states beyond joint position and gravity vector, log.csv, eval.json of its best/, validation starts)
RUNS: dict[str, tuple[str, Path, Path, str]] = {
    "full": (
        "every other state",
        ROOT / "policies/scratch/recovery_full/log.csv",
        ROOT / "policies/scratch/recovery_full/eval.json",
        "the three test poses",
    ),
    # its first run, validated on the test poses as the full state's was; the staged run (to 1.2M, KEY_RUN_LOG)
    # continued from a light state on the moved starts
    "key (first run, to 630k: docs/recovery_key_init/)": (
        "none",
        ROOT / "docs/recovery_key_init/random_init_log.csv",
        ROOT / "docs/recovery_key_init/random_init_eval.json",
        "the three test poses",
    ),
    "key + base angular velocity": (
        "base angular velocity",
        DOCS / "key_plus_base_angular_velocity_log.csv",
        DOCS / "key_plus_base_angular_velocity_eval.json",
        "the test poses tilted, moved and dropped",
    ),
    "key + joint velocity": (
        "joint velocity",
        DOCS / "key_plus_joint_velocity_log.csv",
        DOCS / "key_plus_joint_velocity_eval.json",
        "the test poses tilted, moved and dropped",
    ),
    "key + base position": (
        "base position",
        DOCS / "key_plus_base_position_log.csv",
        DOCS / "key_plus_base_position_eval.json",
        "the test poses tilted, moved and dropped",
    ),
    "key + foot contact": (
        "foot contact",
        DOCS / "key_plus_foot_contact_log.csv",
        DOCS / "key_plus_foot_contact_eval.json",
        "the test poses tilted, moved and dropped",
    ),
    "key + joint torque": (
        "joint torque",
        DOCS / "key_plus_joint_torque_log.csv",
        DOCS / "key_plus_joint_torque_eval.json",
        "the test poses tilted, moved and dropped",
    ),
    # the actor on the key states alone, its critics on the full state (--critic-states full); stopped at 610k
    "key, critics on the full state": (
        "none (the critics see every state)",
        DOCS / "key_full_critics_log.csv",
        DOCS / "key_full_critics_eval.json",
        "the test poses tilted, moved and dropped",
    ),
}


def _log(path: Path) -> list[tuple[int, float]]:
    with open(path, newline="") as f:
        return [(int(r["env_steps"]), float(r["test_return"])) for r in csv.DictReader(f)]


def summarize() -> dict:
    """Each run's figures, read from its files: how far it got, its best validation return and when it first
    passed the key state's best, and how its best/ did on the test poses and 20 random drops."""
    key_step, key_best = max(_log(KEY_RUN_LOG), key=lambda row: row[1])
    runs = {}
    for name, (added, log_path, eval_path, starts) in RUNS.items():
        log = _log(log_path)
        best_step, best = max(log, key=lambda row: row[1])
        passed = next((step for step, value in log if value > key_best), None)
        evaluation = json.loads(eval_path.read_text())
        drops = evaluation.get("random_drops", {})
        runs[name] = {
            "added": added,
            "log": log_path.relative_to(ROOT).as_posix(),
            "validation_starts": starts,
            "steps": log[-1][0],
            "best_return": round(best, 1),
            "best_step": best_step,
            "first_above_key_best": passed,
            "evaluation": eval_path.relative_to(ROOT).as_posix(),
            "test_poses": f"{evaluation['successes']}/{evaluation['episodes']}",
            "drops": f"{drops['successes']}/{drops['episodes']}" if drops else None,
            "overall": round(evaluation["mean_metrics"]["overall"], 3),
            # how each one fails: upright at the end (s_phiN near 1) but low (s_hN: final height / 0.25 m)
            "final_uprightness": round(evaluation["mean_metrics"]["s_phiN"], 3),
            "final_height": round(evaluation["mean_metrics"]["s_hN"], 3),
        }
    return {
        "key_best": round(key_best, 1),
        "key_best_step": key_step,
        "key_run": KEY_RUN_LOG.relative_to(ROOT).as_posix(),
        "runs": runs,
        "distilled": _distilled(),
    }


def _distilled() -> dict:
    """The key-state network fitted to the full-state policy (scripts/recovery_key_distill.py), evaluated as the
    runs are: can the key states carry the skill at all?"""
    evaluation = json.loads((DISTILLED / "eval.json").read_text())
    with open(DISTILLED / "rounds.csv", newline="") as f:
        rounds = list(csv.DictReader(f))
    config = json.loads((DISTILLED / "config.json").read_text())
    saliency = json.loads(SALIENCY.read_text())["importance"]["full_s0"]
    return {
        "teacher": config["teacher"],
        # the teacher's own integrated-gradients share on the key states (the reproduction page's study)
        "teacher_key_share": saliency["key_share"],
        "teacher_key_states": saliency["key_states"],
        "rounds": len(rounds),
        "episodes": sum(int(r["episodes"]) for r in rounds),
        "labels": int(rounds[-1]["labels"]),
        "wall_s": float(rounds[-1]["wall_s"]),
        "student_stood_at_end_last_round": f"{rounds[-1]['stood_at_end']}/{rounds[-1]['episodes']}",
        "test_poses": f"{evaluation['successes']}/{evaluation['episodes']}",
        "drops": f"{evaluation['random_drops']['successes']}/{evaluation['random_drops']['episodes']}",
        "overall": round(evaluation["mean_metrics"]["overall"], 3),
    }


def render(summary: dict) -> str:
    rows = [
        "| run | added to the key states | steps | best validation return (step) | first above "
        f"{summary['key_best']} | best/ on the test poses | random drops | overall | upright at the end (s_phiN) | "
        "height at the end (s_hN) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, r in summary["runs"].items():
        passed = f"{r['first_above_key_best']:,}" if r["first_above_key_best"] is not None else "never"
        rows.append(
            f"| {name} | {r['added']} | {r['steps']:,} | {r['best_return']} ({r['best_step']:,}) | {passed} | "
            f"{r['test_poses']} | {r['drops'] or '-'} | {r['overall']} | {r['final_uprightness']} | "
            f"{r['final_height']} |"
        )
    d = summary["distilled"]
    rows += [
        "",
        "| key-state network fitted to `" + d["teacher"] + "` (DAgger, not RL) | rounds | episodes | labels | "
        "on the test poses | random drops | overall |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        f"| `docs/recovery_key_feedback/distilled/policy` | {d['rounds']} | {d['episodes']} | {d['labels']:,} | "
        f"{d['test_poses']} | {d['drops']} | {d['overall']} |",
    ]
    return "\n".join(rows) + "\n"


def plot(summary: dict, out: Path) -> None:
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, r in summary["runs"].items():
        steps, values = zip(*_log(ROOT / r["log"]), strict=True)
        ax.plot([s / 1e6 for s in steps], values, label=name, linewidth=1.2)
    ax.axhline(summary["key_best"], color="grey", linestyle=":", linewidth=1, label="key state's best to 1.2M steps")
    ax.set_xlabel("environment steps (millions)")
    ax.set_ylabel("validation test return")
    ax.legend(fontsize=8)
    save_figure(fig, out)


def main() -> None:
    out = page_folder(__doc__, DOCS)
    summary = summarize()
    write_page(out, summary, render(summary), lambda path: plot(summary, path), "learning_curves.png")


if __name__ == "__main__":
    main()
