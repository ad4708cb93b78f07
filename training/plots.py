"""Learning-curve figures from a run's CSV logs: returns, lengths and speed; and each reward term."""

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


def plot_reward_terms(terms_path: Path, out_path: Path) -> None:
    """Each reward term's mean per epoch (before weighting, each in [0, 1]): which parts of the reward a run
    learns to earn, and which it gives up (a trot in place earns the contact term and loses the velocity one)."""
    if not terms_path.exists():
        return
    with open(terms_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    steps = [int(r["env_steps"]) for r in rows]
    names = [n for n in rows[0] if n not in ("env_steps", "epoch")]
    fig, ax = plt.subplots(figsize=(10, 4.2))
    for name in names:
        ax.plot(steps, [float(r[name]) if r.get(name) not in (None, "") else float("nan") for r in rows], label=name)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("term value, mean over the epoch's steps")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.suptitle(f"{terms_path.parent.name}: reward terms")
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
