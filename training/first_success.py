"""When did a run first meet its task's criterion? The measure recipes are compared by (time to a working gait).

`a1-train first-success RUN`: every checkpoint snapshot of the run, in step order, is evaluated on the held-out
test starts as `a1-train evaluate` does (10 episodes for gaits, the three test poses for recovery) until one
succeeds in all of them (with `--all`, every snapshot, and how many of them meet it); its environment steps and
wall time (from the snapshot's policy.json) are the answer.
Written to RUN/first_success.json. A report, not a choice: nothing is copied or shipped, so evaluating on the
test starts here tunes nothing. The answer is only as fine as the snapshots (every 25k steps by default).
"""

from __future__ import annotations

import json
from pathlib import Path

from a1_core.tasks import get_task

from training import select
from training.evaluate import STRICTER_BY_KIND, evaluate


def snapshots(run: Path) -> list[Path]:
    found = select.snapshots(run)
    if not found:
        raise SystemExit(f"a1-train: {run} holds no snapshots (snapshots/*/policy.json); train it first")
    return found


def _stricter_counts(run: Path) -> list[str]:
    """The row fields that count the episodes meeting each stricter reading of the run's task (a gait's
    `successes_heading_held`)."""
    task = get_task(json.loads((snapshots(run)[0] / "policy.json").read_text())["task"])
    return [f"successes_{flag}" for flag in STRICTER_BY_KIND.get(task.kind, {})]


def _earlier_rows(run: Path, episodes: int, from_steps: int) -> dict[str, dict]:
    """The snapshots an earlier report on this run already evaluated the same way, by name: a run in progress is
    checked again as it goes, and only its new snapshots cost an evaluation (and those a report written before a
    stricter count existed lacks)."""
    report = run / "first_success.json"
    if not report.exists():
        return {}
    earlier = json.loads(report.read_text())
    if earlier.get("requested_episodes", episodes) != episodes or earlier.get("from_steps") != from_steps:
        return {}
    counts = _stricter_counts(run)
    return {row["snapshot"]: row for row in earlier.get("evaluated", []) if all(c in row for c in counts)}


def _evaluated_row(folder: Path, steps: int, produced: dict, episodes: int) -> dict:
    """One snapshot on the held-out test starts, as a report row (printed as it comes)."""
    result = evaluate(folder, episodes)
    row = {
        "snapshot": folder.name,
        "env_steps": steps,
        "wall_time_h": round(float(produced.get("wall_time_s") or 0.0) / 3600, 3),
        "successes": result["successes"],
        "episodes": result["episodes"],
        "overall": round(result["mean_metrics"]["overall"], 4),
        "mean_forward_velocity": result["mean_metrics"].get("mean_forward_velocity"),
        **{k: v for k, v in result.items() if k.startswith("successes_")},
    }
    print(
        f"{row['snapshot']}: {steps} steps, {row['wall_time_h']:.2f} h: {row['successes']}/{row['episodes']}",
        flush=True,
    )
    return row


def first_success(run: Path, episodes: int = 10, from_steps: int = 0, every: bool = False) -> dict:
    """The first snapshot from `from_steps` on that meets the criterion; with `every`, the snapshots after it are
    evaluated too (a policy that meets it once may not keep it: `met_by` counts those that do)."""
    rows = []
    first = None
    known = _earlier_rows(run, episodes, from_steps)
    for folder in snapshots(run):
        produced = json.loads((folder / "policy.json").read_text()).get("produced_by", {})
        steps = int(produced.get("env_steps") or 0)
        if steps < from_steps:
            continue
        row = known.get(folder.name) or _evaluated_row(folder, steps, produced, episodes)
        rows.append(row)
        if row["successes"] == row["episodes"] and first is None:
            first = row
            if not every:
                break
    summary = {
        "run": str(run),
        "split": "test",
        "episodes": rows[0]["episodes"] if rows else episodes,  # recovery: its three test poses
        "requested_episodes": episodes,
        "from_steps": from_steps,
        "first_success": first,
        "every_snapshot": every,
        "met_by": sum(r["successes"] == r["episodes"] for r in rows),
        # each stricter reading among the snapshots evaluated: the first that meets it in every episode, and how
        # many do (without --all, only those up to the criterion's first)
        "stricter": {
            count: {
                "first": next((r for r in rows if r[count] == r["episodes"]), None),
                "met_by": sum(r[count] == r["episodes"] for r in rows),
            }
            for count in _stricter_counts(run)
        },
        "evaluated": rows,
    }
    (run / "first_success.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def main(run: str, episodes: int, from_steps: int, every: bool = False) -> None:
    summary = first_success(Path(run), episodes, from_steps, every)
    first = summary["first_success"]
    if first is None:
        print(f"a1-train: no snapshot of {run} met the criterion on every test start")
    else:
        print(
            f"a1-train: first met the criterion at {first['env_steps']} steps, {first['wall_time_h']:.2f} h "
            f"(snapshot {first['snapshot']}); written to {run}/first_success.json"
        )
    if every:
        print(f"a1-train: {summary['met_by']} of the {len(summary['evaluated'])} snapshots evaluated met it")
