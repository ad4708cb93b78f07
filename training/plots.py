"""Learning-curve figure from a run's CSV log."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot_learning_curve(log_path: Path, out_path: Path) -> None:
    with open(log_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["return_mean"] not in ("nan", "")]
    if not rows:
        return
    steps = [int(r["env_steps"]) for r in rows]
    tested = "test_return" in rows[0]  # the paper's loop: deterministic test episodes after each epoch
    fig, axes = plt.subplots(1, 3 if tested else 2, figsize=(15 if tested else 10, 3.6))
    axes[0].plot(steps, [float(r["return_mean"]) for r in rows], label="training episodes (last 20)")
    if tested:
        axes[0].plot(steps, [float(r["test_return"]) for r in rows], label="test episodes (deterministic)")
        axes[0].legend(fontsize=8)
        axes[2].plot(steps, [float(r["test_velocity"]) for r in rows], color="tab:green")
        axes[2].set_xlabel("environment steps")
        axes[2].set_ylabel("test forward speed (m/s)")
    axes[0].set_xlabel("environment steps")
    axes[0].set_ylabel("episode return" if tested else "episode return (mean of last 20)")
    axes[1].plot(steps, [float(r["length_mean"]) for r in rows], color="tab:orange")
    axes[1].set_xlabel("environment steps")
    axes[1].set_ylabel("episode length (steps)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(log_path.parent.name)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
