"""Average the actor weights of a run's consecutive snapshots: does a policy averaged over the last few snapshots
keep the task's criterion where the snapshots themselves meet it at one and miss it at the next?

`a1-train average RUN --window K` writes `RUN/averaged_K/snapshots/NAME/` for each snapshot NAME with K-1
snapshots before it: the element-wise mean of those K actors' weights, with NAME's metadata (its steps and wall
time, since the average needs nothing the run did not have by then) and `averaged` in its provenance (the window,
the snapshots' names, steps and weight digests). `a1-train first-success RUN/averaged_K --all` then scores them
exactly as it scores the run's own snapshots. Windows are consecutive snapshot folders, so a gap in the run's
snapshots widens a window (its steps are in `averaged.env_steps`). Averaging checkpoints along one run (as
stochastic weight averaging does) is not in the paper's recipe: a diagnostic here, and a deviation wherever a
policy made this way is used. The run itself is untouched.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import shutil
from pathlib import Path

import torch
from a1_core.checkpoint import CheckpointError, PolicyMetadata, load_policy, save_policy
from a1_core.network import GaussianActor
from a1_core.policy_metadata import METADATA_FILE, WEIGHTS_FILE

from training import select


def _shared(metadata: PolicyMetadata) -> dict:
    """What two policies must agree on to be averaged: everything but their provenance."""
    described = metadata.to_dict()
    described.pop("produced_by", None)
    return described


def _digest(folder: Path) -> str:
    return hashlib.sha256((folder / WEIGHTS_FILE).read_bytes()).hexdigest()


def average(folders: list[Path]) -> tuple[GaussianActor, PolicyMetadata]:
    """The mean of the policies in `folders` (the last one's metadata, its provenance naming them all)."""
    if not folders:
        raise ValueError("no policies to average")
    loaded = [load_policy(folder) for folder in folders]
    reference = _shared(loaded[-1][1])
    for folder, (_, metadata) in zip(folders, loaded, strict=True):
        if _shared(metadata) != reference:
            raise CheckpointError(
                f"{folder}: its layout, bounds, estimator or network differ from {folders[-1]}'s, so their "
                "weights cannot be averaged; average snapshots of one run"
            )
    actor, metadata = loaded[-1]
    states = [a.state_dict() for a, _ in loaded]
    mean = {name: torch.stack([s[name].double() for s in states]).mean(0).float() for name in states[-1]}
    averaged = GaussianActor(actor.obs_dim, metadata.hidden)
    averaged.load_state_dict(mean)
    averaged.eval()
    produced = dict(metadata.produced_by)
    produced["averaged"] = {
        "window": len(folders),
        "from": [folder.name for folder in folders],
        "env_steps": [int(m.produced_by.get("env_steps") or 0) for _, m in loaded],
        "sha256": [_digest(folder) for folder in folders],
        "note": "element-wise mean of these snapshots' actor weights (a1-train average): not the paper's recipe",
    }
    return averaged, dataclasses.replace(metadata, produced_by=produced)


def _made_from(dest: Path) -> list[str] | None:
    """The weight digests an existing average was made from; None when there is none, or it is unreadable (a
    killed earlier call), so it is made again."""
    try:
        produced = json.loads((dest / METADATA_FILE).read_text()).get("produced_by", {})
        return list(produced["averaged"]["sha256"]) if (dest / WEIGHTS_FILE).is_file() else None
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def _forget_scores(out: Path, names: set[str]) -> None:
    """Drop the first-success rows of averages that were remade or removed: its cache is by name, and would
    otherwise report a score of weights that are gone."""
    report = out / "first_success.json"
    if not names or not report.exists():
        return
    summary = json.loads(report.read_text())
    summary["evaluated"] = [row for row in summary.get("evaluated", []) if row.get("snapshot") not in names]
    report.write_text(json.dumps(summary, indent=2) + "\n")


def average_run(run: Path, window: int) -> Path:
    """Every window of `window` consecutive snapshots of `run`, averaged into RUN/averaged_K/snapshots/. An average
    whose snapshots are unchanged is kept (a run in progress is averaged again as it goes, and only its new windows
    cost anything); one whose snapshots changed is remade, one whose last snapshot is gone removed, and a window
    with a snapshot that cannot be read (still being written by the run) skipped with a warning."""
    if window < 2:
        raise SystemExit(f"a1-train: --window {window} averages nothing; give 2 or more snapshots")
    if not (run / "snapshots").is_dir():
        raise SystemExit(f"a1-train: {run} has no snapshots/ folder; give a training run's --out folder")
    found = select.snapshots(run)
    if len(found) < window:
        raise SystemExit(
            f"a1-train: {run} holds {len(found)} snapshots, fewer than --window {window}; train it further first"
        )
    out = run / f"averaged_{window}"
    made, changed, skipped = 0, set(), 0
    ends = {f.name for f in found[window - 1 :]}
    for stale in sorted((out / "snapshots").glob("*")) if (out / "snapshots").is_dir() else []:
        if stale.name not in ends:
            shutil.rmtree(stale)
            changed.add(stale.name)
    for end in range(window - 1, len(found)):
        sources = found[end - window + 1 : end + 1]
        dest = out / "snapshots" / found[end].name
        try:
            if _made_from(dest) == [_digest(folder) for folder in sources]:
                continue
            actor, metadata = average(sources)
        except (OSError, CheckpointError) as err:
            print(f"a1-train: skipped the window ending at {found[end].name}: {err}", flush=True)
            skipped += 1
            continue
        save_policy(dest, actor, metadata)
        made += 1
        changed.add(dest.name)
    _forget_scores(out, changed)
    total = len(list((out / "snapshots").glob("*"))) if (out / "snapshots").is_dir() else 0
    print(
        f"a1-train: {made} averaged snapshots written, {total} in {out}/snapshots"
        + (f" ({skipped} windows skipped)" if skipped else ""),
        flush=True,
    )
    return out
