"""Do averaged snapshots hold the trot criterion more often than the snapshots themselves?

  python -m scripts.snapshot_averaging --add RUN [--window 4]   # after the two first-success calls below
  python -m scripts.snapshot_averaging                          # the page again from the files it holds

A from-scratch trot meets the criterion at one snapshot and misses it at the next (2 of 36 snapshots for the
first key-state run that met it). `a1-train average RUN --window K` averages each K consecutive snapshots' actor
weights; `a1-train first-success RUN --all` and `a1-train first-success RUN/averaged_K --all` score both the
same way (the 10 seeded test starts). `--add` copies those two first_success.json files into
docs/snapshot_averaging/per_run/RUN_NAME/ (a run folder lives outside the repository), and the page compares them
over the snapshots that have both (an average needs K-1 snapshots before its own).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path
from typing import Any

from scripts.generated_table import save_figure, write_page

OUT = Path("docs/snapshot_averaging")
SINGLE, AVERAGED = "single_first_success.json", "averaged_first_success.json"
PER_RUN = "per_run"  # one folder per run added (not "runs/": the repository ignores that name)


def _scores(path: Path, fix: str) -> dict[str, Any]:
    scores = json.loads(path.read_text())
    if not scores.get("every_snapshot"):
        raise SystemExit(
            f"snapshot_averaging: {path} scored only the snapshots up to the first success; run {fix} so every "
            "snapshot is scored"
        )
    return scores


def _names(scores: dict) -> list[str]:
    return [row["snapshot"] for row in scores["evaluated"]]


def add_run(run: Path, window: int, out: Path) -> Path:
    """Copy RUN's and RUN/averaged_K's first-success files into the page's folder (as RUN_NAME_wK); nothing is
    copied when one is missing, incomplete, or scored differently from the other."""
    single, averaged = run / "first_success.json", run / f"averaged_{window}" / "first_success.json"
    if not single.is_file():
        raise SystemExit(f"snapshot_averaging: {single} does not exist; run `a1-train first-success {run} --all`")
    if not averaged.is_file():
        made = ", ".join(sorted(p.name for p in run.glob("averaged_*"))) or "none"
        raise SystemExit(
            f"snapshot_averaging: {averaged} does not exist (averages in {run}: {made}); run `a1-train average {run} "
            f"--window {window}`, then `a1-train first-success {averaged.parent} --all`"
        )
    one = _scores(single, f"`a1-train first-success {run} --all`")
    mean = _scores(averaged, f"`a1-train first-success {averaged.parent} --all`")
    if (one.get("episodes"), one.get("split")) != (mean.get("episodes"), mean.get("split")):
        raise SystemExit(
            f"snapshot_averaging: {single} scored {one.get('episodes')} {one.get('split')} episodes per snapshot and "
            f"{averaged} {mean.get('episodes')} {mean.get('split')}; score both with the same --episodes"
        )
    unscored = [name for name in _names(one)[window - 1 :] if name not in set(_names(mean))]
    if unscored:
        raise SystemExit(
            f"snapshot_averaging: {len(unscored)} averages of {run} are not scored (first {unscored[0]}); run "
            f"`a1-train average {run} --window {window}` and `a1-train first-success {averaged.parent} --all` again"
        )
    dest = out / PER_RUN / f"{run.name}_w{window}"
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(single, dest / SINGLE)
    shutil.copyfile(averaged, dest / AVERAGED)
    (dest / "window.json").write_text(json.dumps({"window": window, "run": run.name}) + "\n")
    return dest


def _met(row: dict) -> bool:
    return int(row["successes"]) == int(row["episodes"])


def _side(rows: list[dict]) -> dict[str, Any]:
    met = [r for r in rows if _met(r)]
    changes = sum(_met(a) != _met(b) for a, b in zip(rows, rows[1:], strict=False))
    return {
        "met_by": len(met),
        "first_met_at_steps": int(met[0]["env_steps"]) if met else None,
        "mean_successes": round(sum(int(r["successes"]) for r in rows) / len(rows), 2),
        "at_least_80_percent": sum(int(r["successes"]) >= 0.8 * int(r["episodes"]) for r in rows),
        "changes": changes,  # neighbouring snapshots of which one meets the criterion and the other not
    }


def compare(folder: Path) -> dict[str, Any]:
    """One run's comparison over the snapshots scored both singly and averaged."""
    again = f"add the run again (--add RUN --window K) once {folder.name}'s snapshots and averages are scored --all"
    single = {r["snapshot"]: r for r in _scores(folder / SINGLE, again)["evaluated"]}
    averaged = {r["snapshot"]: r for r in _scores(folder / AVERAGED, again)["evaluated"]}
    names = sorted(set(single) & set(averaged))
    if not names:
        raise SystemExit(f"snapshot_averaging: {folder} holds no snapshot scored both singly and averaged; {again}")
    return {
        "window": json.loads((folder / "window.json").read_text())["window"],
        "episodes": int(single[names[0]]["episodes"]),
        "snapshots": len(names),
        "from_steps": int(single[names[0]]["env_steps"]),
        "to_steps": int(single[names[-1]]["env_steps"]),
        "single": _side([single[n] for n in names]),
        "averaged": _side([averaged[n] for n in names]),
        "rows": [
            {
                "snapshot": n,
                "env_steps": int(single[n]["env_steps"]),
                "single": single[n]["successes"],
                "averaged": averaged[n]["successes"],
            }
            for n in names
        ],
    }


def _cell(side: dict) -> str:
    first = f"{round(side['first_met_at_steps'] / 1000)}k" if side["first_met_at_steps"] is not None else "never"
    return (
        f"{side['met_by']} | {first} | {side['mean_successes']:.2f} | {side['at_least_80_percent']} | {side['changes']}"
    )


def table(summary: dict[str, dict]) -> str:
    lines = [
        "| run | window | test starts | snapshots compared | single: all met | first all met | mean met | >= 80% "
        "| changes | averaged: all met | first all met | mean met | >= 80% | changes |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, run in summary.items():
        span = f"{run['snapshots']} ({round(run['from_steps'] / 1000)}k-{round(run['to_steps'] / 1000)}k)"
        cells = f"{_cell(run['single'])} | {_cell(run['averaged'])}"
        lines.append(f"| `{name}` | {run['window']} | {run['episodes']} | {span} | {cells} |")
    return "\n".join(lines) + "\n"


def figure(summary: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(summary), 1, figsize=(8, 3 * len(summary)), squeeze=False)
    for ax, (name, run) in zip(axes[:, 0], summary.items(), strict=True):
        steps = [r["env_steps"] / 1000 for r in run["rows"]]
        ax.plot(steps, [r["single"] for r in run["rows"]], "o-", label="snapshot")
        ax.plot(steps, [r["averaged"] for r in run["rows"]], "s--", label=f"mean of {run['window']} snapshots")
        ax.set(title=name, xlabel="environment steps (k)", ylabel=f"test starts met (of {run['episodes']})")
        ax.set_ylim(-0.5, run["episodes"] + 0.5)
        ax.legend(loc="upper left")
    save_figure(fig, path)


def _window(text: str) -> int:
    if not text.isdigit() or int(text) < 2:
        raise argparse.ArgumentTypeError(f"{text!r}: a window averages 2 or more snapshots")
    return int(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--add", type=Path, help="a run folder whose snapshots and averages were scored with --all")
    parser.add_argument("--window", type=_window, default=4, help="with --add: the averages' window (2 or more)")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    if args.add:
        print(f"snapshot_averaging: added {add_run(args.add, args.window, args.out)}")
    folders = sorted(p.parent for p in (args.out / PER_RUN).glob(f"*/{SINGLE}"))
    if not folders:
        raise SystemExit(f"snapshot_averaging: no runs under {args.out / PER_RUN}; add one with --add RUN")
    summary = {folder.name: compare(folder) for folder in folders}
    write_page(args.out, {"runs": summary}, table(summary), lambda p: figure(summary, p), "successes.png")
    print(f"snapshot_averaging: {len(summary)} run(s) -> {args.out / 'README.md'}")


if __name__ == "__main__":
    main()
