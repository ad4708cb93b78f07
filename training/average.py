"""Average the actor weights of a run's consecutive snapshots: does a policy averaged over the last few snapshots
keep the task's criterion where the snapshots themselves meet it at one and miss it at the next?

`a1-train average RUN --window K` writes `RUN/averaged_K/snapshots/NAME/` for each snapshot NAME with K-1
snapshots before it: the element-wise mean of those K actors' weights, with NAME's metadata (its steps and wall
time, since the average needs nothing the run did not have by then) and `averaged_from` in its provenance.
`a1-train first-success RUN/averaged_K --all` then scores them exactly as it scores the run's own snapshots.
Averaging checkpoints along one run (as stochastic weight averaging does) is not in the paper's recipe: a policy
made this way is a deviation wherever it is used. The run itself is untouched.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import torch
from a1_core.checkpoint import CheckpointError, PolicyMetadata, load_policy, save_policy
from a1_core.network import GaussianActor

from training import select


def _shared(metadata: PolicyMetadata) -> dict:
    """What two policies must agree on to be averaged: everything but their provenance."""
    described = metadata.to_dict()
    described.pop("produced_by", None)
    return described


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
    produced["averaged_from"] = [folder.name for folder in folders]
    produced["averaged_env_steps"] = [int(m.produced_by.get("env_steps") or 0) for _, m in loaded]
    return averaged, dataclasses.replace(metadata, produced_by=produced)


def average_run(run: Path, window: int) -> Path:
    """Every window of `window` consecutive snapshots of `run`, averaged into RUN/averaged_K/snapshots/; existing
    averages are kept (a run in progress is averaged again as it goes, only its new windows cost anything)."""
    if window < 2:
        raise SystemExit(f"a1-train: --window {window} averages nothing; give 2 or more snapshots")
    found = select.snapshots(run)
    if len(found) < window:
        raise SystemExit(
            f"a1-train: {run} holds {len(found)} snapshots, fewer than --window {window}; train it further first"
        )
    out = run / f"averaged_{window}"
    made = 0
    for end in range(window - 1, len(found)):
        dest = out / "snapshots" / found[end].name
        names = [f.name for f in found[end - window + 1 : end + 1]]
        if (dest / "policy.json").exists():
            produced = json.loads((dest / "policy.json").read_text()).get("produced_by", {})
            if produced.get("averaged_from") == names:
                continue
        actor, metadata = average(found[end - window + 1 : end + 1])
        save_policy(dest, actor, metadata)
        made += 1
    print(f"a1-train: {made} averaged snapshots written, {len(found) - window + 1} in {out}/snapshots", flush=True)
    return out
