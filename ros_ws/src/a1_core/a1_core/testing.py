"""Test helpers for code that loads policies: a small known policy written as the checkpoint format stores one.
Used by the packages' own tests and the suite in tests/."""

from __future__ import annotations

from pathlib import Path

import torch

from a1_core.checkpoint import PolicyMetadata, save_policy, standing_policy
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.tasks import get_task


def wobbly_policy(
    folder: Path,
    layout: Layout | None = None,
    seed: int = 0,
    scale: float = 0.02,
    estimator: EstimatorConfig | None = None,
) -> Path:
    """A standing policy whose output also depends (a little) on every input: a known, non-trivial policy."""
    task = get_task("trot")
    layout = layout or Layout.named("full", phase=True)
    estimator = estimator or EstimatorConfig()
    actor = standing_policy(task.name, layout, task.action_bounds, estimator)
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        last = actor.net[-1]
        assert isinstance(last, torch.nn.Linear)
        last.weight[: actor.action_dim] = scale * torch.randn(last.weight[: actor.action_dim].shape, generator=gen)
    save_policy(
        folder,
        actor,
        PolicyMetadata(
            task.name, layout, task.action_bounds, estimator, produced_by={"command": "tests", "trained": False}
        ),
    )
    return folder
