"""What scripts.stage_run writes into a staged run's README: the continuation command of a run that was itself a
continuation drops the flags that began it, since the staged light state replaces them."""

from __future__ import annotations

import json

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


def _folder(path, first: int, last: int, seed: int = 0, extra: str = ""):
    """A run or staged folder: its config and a log of 5000-step epochs from `first` to `last` steps."""
    import json

    path.mkdir()
    (path / "config.json").write_text(
        json.dumps({"task": "recovery", "states": "key", "seed": seed, "epoch_steps": 5000})
    )
    head = "env_steps,return_mean,length_mean,test_return,test_velocity" + (",symmetry" if extra else "")
    rows = [
        f"{s},{s / 1000:.1f},250,{s / 900:.1f},0.0" + (f",{extra}" if extra else "")
        for s in range(first, last + 1, 5000)
    ]
    (path / "log.csv").write_text("\n".join([head, *rows]) + "\n")
    return path


def test_a_restaged_light_state_continuation_keeps_the_staged_log_before_it(tmp_path):
    """Restaging a continuation used to replace the staged log with the continuation's own, which starts where it
    resumed, so the folder lost the steps before (recovery_key's log began at 635k)."""
    from scripts.stage_run import _rows, is_continuation_of, stage_logs

    dest = _folder(tmp_path / "dest", 5000, 610000)
    run = _folder(tmp_path / "run", 615000, 820000, extra="nan")
    config = json.loads((run / "config.json").read_text())
    (run / "config.json").write_text(json.dumps({**config, "mirror_fraction": 0.0, "velocity_frame": "heading"}))
    assert is_continuation_of(run, dest)  # settings the staged config predates are their defaults
    stage_logs(run, dest)
    steps = [int(r["env_steps"]) for r in _rows(dest / "log.csv")]
    assert steps == list(range(5000, 820001, 5000))
    assert _rows(dest / "log.csv")[0]["symmetry"] == "" and (dest / "learning_curve.png").is_file()
    stage_logs(run, dest)  # again, as the run goes on: the same log, not the continuation twice
    assert [int(r["env_steps"]) for r in _rows(dest / "log.csv")] == steps


def test_a_run_from_the_start_or_of_another_seed_replaces_the_staged_log(tmp_path):
    from scripts.stage_run import _rows, is_continuation_of, stage_logs

    dest = _folder(tmp_path / "dest", 5000, 610000)
    fresh = _folder(tmp_path / "fresh", 5000, 200000)
    other = _folder(tmp_path / "other", 615000, 700000, seed=1)
    assert not is_continuation_of(fresh, dest) and not is_continuation_of(other, dest)
    # the same run continued, but tested on other validation starts (recovery_key's after 630k): another curve
    moved = _folder(tmp_path / "moved", 615000, 700000)
    (moved / "policy").mkdir()
    for folder, starts in ((dest, "f5034569fa60c3a3"), (moved / "policy", "0123456789abcdef")):
        (folder / "policy.json").write_text(json.dumps({"produced_by": {"validation_starts": starts}}))
    assert not is_continuation_of(moved, dest)
    stage_logs(fresh, dest)
    assert [int(r["env_steps"]) for r in _rows(dest / "log.csv")][-1] == 200000


def test_keeping_the_staged_policy_needs_a_continuation_of_its_run(tmp_path, monkeypatch):
    import sys

    import pytest

    from scripts import stage_run

    dest = _folder(tmp_path / "dest", 5000, 610000)
    (dest / "policy.json").write_text("{}")
    other = _folder(tmp_path / "other", 615000, 700000, seed=1)
    (other / "state_light.pt").write_bytes(b"")
    monkeypatch.setattr(sys, "argv", ["stage_run", str(other), str(dest), "--policy", "kept"])
    with pytest.raises(SystemExit, match="must continue that run"):
        stage_run.main()


def test_a_restaged_continuation_joins_its_first_success_report_after_the_staged_one(tmp_path):
    from scripts.stage_run import stage_logs
    from training.first_success import report

    def row(steps: int, successes: int) -> dict:
        return {"snapshot": f"{steps:08d}", "env_steps": steps, "successes": successes, "episodes": 10}

    dest = _folder(tmp_path / "dest", 5000, 610000)
    run = _folder(tmp_path / "run", 615000, 700000)
    staged = report("/runs/a", [row(300000, 3), row(600000, 10)], 10, 0, True, [])
    (dest / "first_success.json").write_text(json.dumps(staged))
    (run / "first_success.json").write_text(json.dumps(report("/runs/b", [row(625000, 2)], 10, 0, True, [])))
    stage_logs(run, dest)
    both = json.loads((dest / "first_success.json").read_text())
    assert [r["env_steps"] for r in both["evaluated"]] == [300000, 600000, 625000]
    assert both["first_success"]["env_steps"] == 600000 and both["met_by"] == 1 and both["every_snapshot"]
    stage_logs(run, dest)  # restaged: the same report
    assert json.loads((dest / "first_success.json").read_text()) == both
    other = report("/runs/b", [row(625000, 2)], 3, 0, True, [])  # made with other episodes: not one report
    (run / "first_success.json").write_text(json.dumps(other))
    stage_logs(run, dest)
    assert json.loads((dest / "first_success.json").read_text()) == both
