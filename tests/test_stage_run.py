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


def _folder(path, first: int, last: int, seed: int = 0, extra: str = "", resumed_from=None):
    """A run or staged folder: its config, a log of 5000-step epochs from `first` to `last` steps, and for a run
    the command its latest policy records (with `--resume-from` when it continues a light state)."""
    path.mkdir()
    config = {"task": "recovery", "states": "key", "seed": seed, "epoch_steps": 5000}
    (path / "config.json").write_text(json.dumps(config))
    head = "env_steps,return_mean,length_mean,test_return,test_velocity" + (",symmetry" if extra else "")
    rows = [
        f"{s},{s / 1000:.1f},250,{s / 900:.1f},0.0" + (f",{extra}" if extra else "")
        for s in range(first, last + 1, 5000)
    ]
    (path / "log.csv").write_text("\n".join([head, *rows]) + "\n")
    command = f"a1-train train --task recovery --out {path}"
    if resumed_from is not None:
        command += f" --resume-from {resumed_from / 'training_state.pt'}"
    (path / "policy").mkdir()
    (path / "policy" / "policy.json").write_text(json.dumps({"produced_by": {"command": command}}))
    return path


def test_a_restaged_light_state_continuation_keeps_the_staged_log_before_it(tmp_path):
    """Restaging a continuation used to replace the staged log with the continuation's own, which starts where it
    resumed, so the folder lost the steps before (recovery_key's log began at 635k)."""
    from scripts.stage_run import _rows, is_continuation_of, stage_logs

    dest = _folder(tmp_path / "dest", 5000, 610000)
    run = _folder(tmp_path / "run", 615000, 820000, extra="nan", resumed_from=dest)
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
    # a fresh run's first row lies past its first epoch too (an epoch ends with whole episodes): 5020 steps
    fresh = _folder(tmp_path / "fresh", 5020, 200020)
    other = _folder(tmp_path / "other", 615000, 700000, seed=1, resumed_from=dest)
    elsewhere = _folder(tmp_path / "elsewhere", 615000, 700000, resumed_from=tmp_path / "another_stage")
    assert not any(is_continuation_of(r, dest) for r in (fresh, other, elsewhere))
    # the same run continued, but tested on other validation starts (recovery_key's after 630k): another curve
    moved = _folder(tmp_path / "moved", 615000, 700000, resumed_from=dest)
    for folder, starts in ((dest, "f5034569fa60c3a3"), (moved / "policy", "0123456789abcdef")):
        made = json.loads((folder / "policy.json").read_text()) if (folder / "policy.json").exists() else {}
        made.setdefault("produced_by", {})["validation_starts"] = starts
        (folder / "policy.json").write_text(json.dumps(made))
    assert not is_continuation_of(moved, dest)
    stage_logs(fresh, dest)
    assert [int(r["env_steps"]) for r in _rows(dest / "log.csv")] == list(range(5020, 200021, 5000))


def test_keeping_the_staged_policy_needs_a_continuation_of_its_run(tmp_path, monkeypatch):
    import sys

    import pytest

    from scripts import stage_run

    dest = _folder(tmp_path / "dest", 5000, 610000)
    (dest / "policy.json").write_text("{}")
    other = _folder(tmp_path / "other", 615000, 700000, seed=1, resumed_from=dest)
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
    run = _folder(tmp_path / "run", 615000, 700000, resumed_from=dest)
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


def test_a_continuation_staged_with_the_kept_policy_keeps_it_and_its_evaluation(tmp_path, monkeypatch):
    """`--policy kept`: the policy, selection and eval.json already staged stay; the log is joined; the README says
    which command continued the run and that the exact resume is that one."""
    import shutil
    import sys
    from pathlib import Path

    from scripts import stage_run

    source = Path(__file__).resolve().parents[1] / "policies/scratch/recovery_key_full_critics"
    dest, run = tmp_path / "dest", tmp_path / "run"
    dest.mkdir(), (run / "policy").mkdir(parents=True)
    for name in ("policy.json", "policy.safetensors", "eval.json", "config.json", "training_state.pt"):
        shutil.copy2(source / name, dest / name)
    shutil.copy2(source / "config.json", run / "config.json")
    shutil.copy2(source / "training_state.pt", run / "state_light.pt")
    lines = (source / "log.csv").read_text().splitlines()
    cut = next(n for n, line in enumerate(lines) if line.startswith("615000,"))
    (dest / "log.csv").write_text("\n".join(lines[:cut]) + "\n")
    (run / "log.csv").write_text("\n".join(lines[:1] + lines[cut:]) + "\n")
    made = json.loads((source / "policy.json").read_text())
    continued = f"a1-train train --task recovery --out {run} --resume-from {dest / 'training_state.pt'}"
    made["produced_by"]["command"] = continued
    (run / "policy" / "policy.json").write_text(json.dumps(made))
    before = {n: (dest / n).read_bytes() for n in ("policy.json", "policy.safetensors", "eval.json")}
    monkeypatch.setattr(sys, "argv", ["stage_run", str(run), str(dest), "--policy", "kept"])
    stage_run.main()
    assert {n: (dest / n).read_bytes() for n in before} == before
    readme = (dest / "README.md").read_text()
    assert f"```bash\n{continued}\n```" in readme and "run the continuation's command again" in readme
    assert "--policy kept`" in readme and "The policy here is the continued run's `best/`" in readme
    assert "0/3 episodes" in readme  # the kept evaluation, quoted
    assert (dest / "log.csv").read_text().splitlines() == lines
