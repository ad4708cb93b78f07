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
from training.evaluate import STRICTER_BY_KIND, evaluate, stricter_count, stricter_counts


def snapshots(run: Path) -> list[Path]:
    found = select.snapshots(run)
    if not found:
        raise SystemExit(f"a1-train: {run} holds no snapshots (snapshots/*/policy.json); train it first")
    return found


def _stricter_counts(run: Path) -> list[str]:
    """The row fields that count the episodes meeting each stricter reading of the run's task (a gait's
    `successes_heading_held`)."""
    task = get_task(json.loads((snapshots(run)[0] / "policy.json").read_text())["task"])
    return [stricter_count(flag) for flag in STRICTER_BY_KIND.get(task.kind, {})]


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
        **stricter_counts(result),
    }
    print(
        f"{row['snapshot']}: {steps} steps, {row['wall_time_h']:.2f} h: {row['successes']}/{row['episodes']}",
        flush=True,
    )
    return row


def report(run: str, rows: list[dict], episodes: int, from_steps: int, every: bool, counts: list[str]) -> dict:
    """first_success.json from its rows (the snapshots evaluated, in step order)."""
    return {
        "run": run,
        "split": "test",
        "episodes": rows[0]["episodes"] if rows else episodes,  # recovery: its three test poses
        "requested_episodes": episodes,
        "from_steps": from_steps,
        "first_success": next((r for r in rows if r["successes"] == r["episodes"]), None),
        "every_snapshot": every,
        "met_by": sum(r["successes"] == r["episodes"] for r in rows),
        # each stricter reading among the snapshots evaluated: the first that meets it in every episode, and how
        # many do (without --all, only those up to the criterion's first; a row from before the count, none)
        "stricter": {
            count: {
                "first": next((r for r in rows if r.get(count) == r["episodes"]), None),
                "met_by": sum(r.get(count) == r["episodes"] for r in rows),
                "unmeasured": sum(count not in r for r in rows),  # rows from a report older than the count
            }
            for count in counts
        },
        "evaluated": rows,
    }


def joined(earlier: dict, later: dict) -> dict | None:
    """The report of a run continued from a light state, `later`, after the report of the run it continues,
    `earlier` (the snapshots before the continuation's first are the earlier run's); None where the two were not
    made the same way (other episodes or a later start), so neither is passed off as part of the other."""
    same = all(earlier.get(k) == later.get(k) for k in ("split", "requested_episodes", "from_steps"))
    if not same or not later["evaluated"]:
        return None
    start = later["evaluated"][0]["env_steps"]
    rows = [r for r in earlier["evaluated"] if r["env_steps"] < start] + later["evaluated"]
    every = bool(earlier.get("every_snapshot")) and bool(later.get("every_snapshot"))
    counts = list(dict.fromkeys([*later.get("stricter", {}), *earlier.get("stricter", {})]))
    both = report(later["run"], rows, later["requested_episodes"], later["from_steps"], every, counts)
    return {**both, "continues": earlier.get("continues", earlier["run"])}  # where the earlier rows' snapshots were


def first_success(run: Path, episodes: int = 10, from_steps: int = 0, every: bool = False) -> dict:
    """The first snapshot from `from_steps` on that meets the criterion; with `every`, the snapshots after it are
    evaluated too (a policy that meets it once may not keep it: `met_by` counts those that do)."""
    rows = []
    known = _earlier_rows(run, episodes, from_steps)
    for folder in snapshots(run):
        produced = json.loads((folder / "policy.json").read_text()).get("produced_by", {})
        steps = int(produced.get("env_steps") or 0)
        if steps < from_steps:
            continue
        row = known.get(folder.name) or _evaluated_row(folder, steps, produced, episodes)
        rows.append(row)
        if row["successes"] == row["episodes"] and not every:
            break
    summary = report(str(run), rows, episodes, from_steps, every, _stricter_counts(run))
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
