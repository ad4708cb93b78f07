"""What scripts.stage_run writes into a staged run's README: the continuation command of a run that was itself a
continuation drops the flags that began it, since the staged light state replaces them."""

from __future__ import annotations

from scripts.stage_run import _with_out


def test_the_continuation_command_replaces_the_one_that_began_the_run():
    began = (
        "a1-train train --recipe paper --overlap --task recovery --states key --seed 0 --out /runs/a "
        "--resume-from policies/scratch/recovery_key/training_state.pt --reset-best"
    )
    assert _with_out(began, "NEW") == (
        "a1-train train --recipe paper --overlap --task recovery --states key --seed 0 --out NEW"
    )
    plain = "a1-train train --recipe paper --task trot --states full --seed 0 --out /runs/b"
    assert _with_out(plain, "NEW") == plain.replace("/runs/b", "NEW")


def test_every_policy_trained_by_a_named_recipe_says_which_recipe_and_algorithm_in_its_metadata():
    """The issue's promise that every figure can say which algorithm produced it: policy.json names the recipe
    and the learner wherever its run used a named recipe (two early from-scratch runs, staged before the fields
    existed, have them from their own run_config)."""
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "policies"
    named = 0
    for path in sorted(root.glob("*/*/policy.json")):
        made = json.loads(path.read_text()).get("produced_by", {})
        config = made.get("run_config", {})
        if config.get("recipe") in ("paper", "crossq", "droq"):
            named += 1
            algorithm = config["sac"].get("algorithm", "sac")
            assert (made.get("recipe"), made.get("algorithm")) == (config["recipe"], algorithm), path
    assert named >= 7
