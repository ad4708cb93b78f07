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
