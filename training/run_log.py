"""A run's log.csv and, in the paper's loop, reward_terms.csv (TermsLog): their columns (older runs lack the newer
ones), and rows dropped back to where a resumed run starts, so the logs of a stopped and resumed run read as one
run's."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import torch

LOG_FILE = "log.csv"
_COUNTS = ("env_steps", "updates", "episodes")
_LOSSES = ("critic_loss", "actor_loss", "alpha", "entropy", "smoothing")
_PROGRESS = ("env_steps_per_s", "wall_s", "forward_velocity", "target_velocity")
# "symmetry": the actor's mirror-symmetry loss (sac.mirror_loss), NaN when off; logs begun before it lack it
LOG_COLUMNS = (*_COUNTS, "return_mean", "length_mean", *_LOSSES, *_PROGRESS, "bc", "bc_kept", "symmetry")
EPOCH_LOSSES = (*_LOSSES, "symmetry")  # the update statistics an epoch row holds (cloning has no epoch loop)
STEP_LOSSES = (*_LOSSES, "bc", "bc_kept", "symmetry")  # and a row of the project recipe's loop
# the paper's loop: per epoch, with the test episodes and where the time went
EPOCH_LOG_COLUMNS = (
    *_COUNTS,
    "epoch",
    "return_mean",
    "length_mean",
    "test_return",
    "test_length",
    "test_velocity",
    *_LOSSES,
    *_PROGRESS[:1],
    "collect_s",
    "update_s",
    *_PROGRESS[1:],
    "symmetry",
)


TERMS_FILE = "reward_terms.csv"  # the paper's loop: each reward term's mean over an epoch's collected steps


class TermsLog:
    """reward_terms.csv: a row per epoch, the task's reward terms as columns (fixed by the file's header, or by
    the first row of a new file); runs older than it start the file where they resume."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.columns: tuple[str, ...] | None = None
        if path.exists() and path.stat().st_size:
            self.columns = log_columns(path)

    def write(self, row: dict[str, object]) -> None:
        if self.columns is None and not set(row) - {"env_steps", "epoch"}:
            return  # no terms to fix the header by (an epoch without steps): wait for one that has them
        new = self.columns is None
        if self.columns is None:
            self.columns = tuple(row)
        with open(self.path, "a", newline="") as f:
            writer = csv.DictWriter(f, self.columns, extrasaction="ignore")
            if new:
                writer.writeheader()
            writer.writerow(row)


def log_columns(path: Path, fresh: tuple[str, ...] = LOG_COLUMNS) -> tuple[str, ...]:
    """The columns of an existing log (older runs lack the newer ones), or `fresh` for a new one."""
    if not path.exists() or path.stat().st_size == 0:
        return fresh
    with open(path, newline="") as f:
        return tuple(next(csv.reader(f)))


def truncate_log(path: Path, env_steps: int) -> None:
    """Drop log rows written after the checkpoint a run resumes from, which the resumed run writes again."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return
    step_column = rows[0].index("env_steps")
    kept = [rows[0], *(r for r in rows[1:] if r and int(r[step_column]) <= env_steps)]
    if len(kept) < len(rows):
        tmp = path.with_suffix(".tmp")
        with open(tmp, "w", newline="") as f:
            csv.writer(f).writerows(kept)
        os.replace(tmp, path)


def recent_rows(recent: torch.Tensor) -> list[list[float]]:
    """Saved recent episodes; checkpoints from before speeds were kept have two columns (speed NaN)."""
    rows = recent.tolist()
    return [row if len(row) >= 3 else [*row, float("nan")] for row in rows]
