"""Learning curves of several runs on one figure, against environment steps and against wall time.

  python -m scripts.compare_learning_curves policies/scratch/trot_full_sigma05 policies/scratch/trot_key_sigma05 \
      --out docs/training_method/learning_curves.png

Reads each folder's `log.csv` (a staged run's copy of its training log): the deterministic test episodes' mean
return and forward speed per epoch. Wall time counts whatever else ran on the machine, as the logs do.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_log(folder: Path) -> dict[str, list[float]]:
    with open(folder / "log.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("test_return") not in (None, "", "nan")]
    return {
        "steps": [float(r["env_steps"]) / 1e6 for r in rows],
        "hours": [float(r["wall_s"]) / 3600 for r in rows],
        "test_return": [float(r["test_return"]) for r in rows],
        "test_velocity": [float(r["test_velocity"]) for r in rows],
    }


def plot(folders: list[Path], out: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharey="row")
    for folder in folders:
        log = read_log(folder)
        name = f"{folder.parent.name}/{folder.name}"
        for col, x in enumerate(("steps", "hours")):
            axes[0, col].plot(log[x], log["test_return"], label=name, linewidth=1.2)
            axes[1, col].plot(log[x], log["test_velocity"], label=name, linewidth=1.2)
    for col, label in enumerate(("environment steps (millions)", "wall time (h, 2-core machine)")):
        axes[1, col].set_xlabel(label)
    axes[0, 0].set_ylabel("test return (validation episodes)")
    axes[1, 0].set_ylabel("test forward speed (m/s)")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    axes[1, 0].axhline(0.4, color="grey", linestyle="--", linewidth=0.8)  # the trot criterion's speed
    axes[1, 1].axhline(0.4, color="grey", linestyle="--", linewidth=0.8)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path, help="folders with a log.csv (staged runs)")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    plot(args.folders, args.out)
    print(f"compare_learning_curves: {args.out}")


if __name__ == "__main__":
    main()
