"""Write policies/stand_full: a network that outputs the nominal standing pose for any input.

It is the graph's and the tests' known-answer policy (not a trained one): `python -m
scripts.make_standing_policy`.
"""

from __future__ import annotations

from pathlib import Path

from a1_core.checkpoint import PolicyMetadata, save_policy, standing_policy
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    task = get_task("trot")
    layout = Layout.named("full", phase=True)
    estimator = EstimatorConfig()
    actor = standing_policy(task.name, layout, task.action_bounds, estimator)
    meta = PolicyMetadata(
        task.name,
        layout,
        task.action_bounds,
        estimator,
        produced_by={"command": "python -m scripts.make_standing_policy", "trained": False},
    )
    print(save_policy(ROOT / "policies" / "stand_full", actor, meta))


if __name__ == "__main__":
    main()
