"""Do mirrored replay samples, or a mirror-symmetry loss on the actor, make a key-state trot symmetric as it learns,
and does it then hold its heading?

  python -m scripts.mirror_learning --out docs/trot_mirror

For each listed run (its folder outside the repository, and the policy folder it is staged into), every checkpoint
snapshot is rolled out from the first `STARTS` of the trot's held-out test starts: how far the policy is from its
own mirror image where it walks (`heading_drift.mirror_asymmetry`, rad) and how far it has turned after 10 s (deg,
absolute). The criterion per snapshot comes from the run's `first_success.json` (`a1-train first-success`). The
staged policy (the run's best/, or what `a1-train select` chose) is rolled out the same way, which is what a test
repeats. Snapshots already in the committed summary are not rolled out again, so a run in progress costs only its
new ones. Writes `summary.json`, `asymmetry.png` and the README table, rendered from the summary alone.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np
from a1_core.controller import PolicyController

from scripts.generated_table import page_folder, save_figure, write_page
from scripts.heading_drift import yaw_track
from training.select import snapshots

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs/trot_mirror"
SCRATCH = Path("/work/runs/scratch")
# label -> (run folder, staged policy folder in the repository)
RUNS = {
    "key, mirrored samples": (SCRATCH / "trot_key_mirror_sigma05_s0", "policies/scratch/trot_key_mirror_sigma05"),
    "key, critics on the full state": (
        SCRATCH / "trot_key_full_critics_sigma05_s0",
        "policies/scratch/trot_key_full_critics_sigma05",
    ),
    "key, mirror loss 1": (
        SCRATCH / "trot_key_symmetry1_sigma05_s0",
        "policies/scratch/trot_key_symmetry1_sigma05",
    ),
    "key, critics on the full state, velocity in the initial heading": (
        SCRATCH / "trot_key_initial_full_critics_sigma05_s0",
        "policies/scratch/trot_key_initial_full_critics_sigma05",
    ),
}
STARTS = 5  # of the 10 held-out test starts: enough to tell a symmetric snapshot from a turning one
TABLE_EVERY = 100_000  # steps between the table's rows


def each_start(folder: Path) -> list[dict]:
    """The policy in `folder` from each of the first STARTS test starts: asymmetry (rad), |yaw| at 10 s (deg)."""
    controller = PolicyController.load(folder)
    tracks = [yaw_track(controller, index) for index in range(STARTS)]
    return [
        {"mirror_asymmetry_rad": round(asymmetry, 4), "abs_yaw_10s_deg": round(abs(float(yaw[-1])), 1)}
        for yaw, _, asymmetry in tracks
    ]


def medians(starts: list[dict]) -> dict:
    return {key: round(float(np.median([s[key] for s in starts])), 4) for key in starts[0]}


def measure(folder: Path) -> dict:
    """The medians over the first STARTS test starts."""
    return medians(each_start(folder))


def _successes(run: Path) -> dict[int, str]:
    """Successes per snapshot's steps from the run's first_success.json ("k/n"), where it has been written."""
    report = run / "first_success.json"
    if not report.exists():
        return {}
    rows = json.loads(report.read_text())["evaluated"]
    return {int(r["env_steps"]): f"{r['successes']}/{r['episodes']}" for r in rows}


def summarize_run(label: str, run: Path, staged: str, earlier: dict) -> dict:
    known = {row["env_steps"]: row for row in earlier.get("snapshots", [])}
    successes = _successes(run)
    rows = []
    for folder in snapshots(run):
        steps = int(json.loads((folder / "policy.json").read_text())["produced_by"]["env_steps"])
        row = known.get(steps) or {"env_steps": steps, **measure(folder)}
        row["successes"] = successes.get(steps, row.get("successes"))
        rows.append(row)
        print(f"{label}: {steps} steps: {row}", flush=True)
    best = json.loads((ROOT / staged / "policy.json").read_text())["produced_by"]
    starts = each_start(ROOT / staged)
    return {
        "run": str(run),
        "staged": staged,
        "staged_env_steps": int(best["env_steps"]),
        "staged_starts": starts,
        "staged_measure": medians(starts),
        "snapshots": rows,
    }


def summarize(previous: dict) -> dict:
    runs = {}
    for label, (run, staged) in RUNS.items():
        runs[label] = summarize_run(label, run, staged, previous.get("runs", {}).get(label, {}))
    return {"starts": STARTS, "runs": runs}


def _near(rows: list[dict], steps: int) -> dict | None:
    """The snapshot closest to `steps`, if one lies within half a snapshot interval (25k steps) of it."""
    close = [r for r in rows if abs(r["env_steps"] - steps) <= 12_500]
    return min(close, key=lambda r: abs(r["env_steps"] - steps)) if close else None


def render(summary: dict) -> str:
    runs = summary["runs"]
    heads = " | ".join(f"{label}: asymmetry, rad; turned after 10 s, deg; criterion" for label in runs)
    rows = [f"| steps | {heads} |", "| --- |" + " --- |" * len(runs)]
    last = max(r["env_steps"] for run in runs.values() for r in run["snapshots"])
    for steps in range(TABLE_EVERY, last + TABLE_EVERY // 2, TABLE_EVERY):
        cells = []
        for run in runs.values():
            row = _near(run["snapshots"], steps)
            if row is None:
                cells.append("")
                continue
            criterion = row["successes"] or "not evaluated"
            cells.append(f"{row['mirror_asymmetry_rad']:.3f}; {row['abs_yaw_10s_deg']:.1f}; {criterion}")
        rows.append(f"| {steps // 1000}k | " + " | ".join(cells) + " |")
    staged = " | ".join(
        f"{run['staged_measure']['mirror_asymmetry_rad']:.3f}; {run['staged_measure']['abs_yaw_10s_deg']:.1f} "
        f"(`{run['staged']}`, {run['staged_env_steps']} steps)"
        for run in runs.values()
    )
    rows.append(f"| staged policy | {staged} |")
    return "\n".join(rows) + "\n"


def plot(summary: dict, out: Path) -> None:
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for n, (label, run) in enumerate(summary["runs"].items()):
        steps = [r["env_steps"] / 1e6 for r in run["snapshots"]]
        top.plot(steps, [r["mirror_asymmetry_rad"] for r in run["snapshots"]], color=f"C{n}", label=label)
        bottom.plot(steps, [r["abs_yaw_10s_deg"] for r in run["snapshots"]], color=f"C{n}", label=label)
    top.set_ylabel("mirror asymmetry (rad)")
    bottom.axhline(15, color="grey", lw=0.8, ls="--", label="15 deg")
    bottom.set_ylabel("|yaw| after 10 s (deg)")
    bottom.set_xlabel("environment steps (millions)")
    top.legend(fontsize=8)
    bottom.legend(fontsize=8)
    save_figure(fig, out)


def main() -> None:
    out = page_folder(__doc__, DOCS)
    previous_path = out / "summary.json"
    previous = json.loads(previous_path.read_text()) if previous_path.exists() else {}
    summary = summarize(previous)
    write_page(out, summary, render(summary), lambda path: plot(summary, path), "asymmetry.png")


if __name__ == "__main__":
    main()
