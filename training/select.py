"""Choose a run's policy by evaluation rather than by training return.

`best/` holds the policy with the best mean return of an epoch's few deterministic test episodes; that is
not the same as meeting the task's criterion (a gait that trots in place can out-score one that walks but
stumbles now and then, and a key-state trot's return is not its heading error). This evaluates
`best/`, `policy/` and every checkpoint snapshot on the same seeded validation starts (never the test starts
eval.json reports), ranks them by successes, then by the overall task metric, writes `selection.json` and
copies the winner to `selected/`. `--rank-by heading_held` ranks a gait's folders by the episodes that also hold
their heading first (training/evaluate.py `holds_heading`), for a run whose trots meet the criterion while they
turn.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from a1_core.tasks import get_task
from tqdm import tqdm

from training.evaluate import STRICTER_BY_KIND, evaluate, ranking, stricter_count, stricter_counts

RANKS = ("criterion", *sorted({flag for flags in STRICTER_BY_KIND.values() for flag in flags}))


def rank_key(result: dict, rank_by: str) -> tuple:
    """How two evaluations compare: by the criterion (successes, then overall), or first by the episodes that meet
    a stricter reading of it (its `successes_<flag>` count)."""
    if rank_by == "criterion":
        return ranking(result)
    count = stricter_count(rank_by)  # select() refused a ranking the task lacks before evaluating
    return (result[count], *ranking(result))


def snapshots(run: Path) -> list[Path]:
    """A run's checkpoint snapshots (policy folders), in step order."""
    return sorted(p for p in (run / "snapshots").glob("*") if (p / "policy.json").exists())


def candidates(run: Path) -> list[Path]:
    """Policy folders of a run: the snapshots in step order, then the latest and the best-return one."""
    named = [run / name for name in ("policy", "best") if (run / name / "policy.json").exists()]
    return snapshots(run) + named


def select(run: Path, episodes: int = 3, duration: float = 10.0, rank_by: str = "criterion") -> dict:
    """Evaluate every policy folder of `run` on `episodes` validation starts of `duration` seconds each, and choose
    by `rank_by` (one of RANKS)."""
    folders = candidates(run)
    if not folders:
        raise SystemExit(f"a1-train: {run} holds no policy folders; train it first (a1-train train --out {run})")
    if rank_by != "criterion":  # refused before minutes of rollouts
        task = get_task(json.loads((folders[0] / "policy.json").read_text())["task"])
        if rank_by not in STRICTER_BY_KIND.get(task.kind, {}):
            raise SystemExit(
                f"a1-train: --rank-by {rank_by} is not a reading of a {task.kind}'s evaluation; use criterion"
            )
    # validation starts: the test starts that eval.json reports are never used to choose
    results = {
        folder: evaluate(folder, episodes, duration=duration, split="validation")
        for folder in tqdm(folders, desc="evaluating", unit="policy")
    }
    rows = []
    for folder, result in results.items():
        produced = json.loads((folder / "policy.json").read_text()).get("produced_by", {})
        rows.append(
            {
                "policy": folder.name,
                "env_steps": produced.get("env_steps"),
                "successes": result["successes"],
                "episodes": result["episodes"],
                "overall": result["mean_metrics"]["overall"],
                "mean_forward_velocity": result["mean_metrics"].get("mean_forward_velocity"),
                **stricter_counts(result),
            }
        )
    best_folder = max(results, key=lambda folder: rank_key(results[folder], rank_by))
    winner = rows[folders.index(best_folder)]
    selected = run / "selected"
    if selected.exists():
        shutil.rmtree(selected)
    shutil.copytree(best_folder, selected)
    summary = {
        "run": str(run),
        "split": "validation",  # selections before session 23 do not say; some of them chose on the test starts
        "episodes": episodes,
        "duration_s": duration,
        "ranked_by": rank_by,
        "selected": winner,
        "candidates": rows,
    }
    (run / "selection.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def main(run: str, episodes: int, rank_by: str = "criterion") -> None:
    summary = select(Path(run), episodes, rank_by=rank_by)
    for row in summary["candidates"]:
        speed = row["mean_forward_velocity"]
        print(
            f"{row['policy']:>10} {row['env_steps'] or 0:>8} steps: {row['successes']}/{row['episodes']} "
            f"overall {row['overall']:.3f}" + ("" if speed is None else f" speed {speed:.3f} m/s")
        )
    print(f"a1-train: selected {summary['selected']['policy']}, copied to {run}/selected")
