"""`a1-train sweep`: groups crossed into runs, each an independent resumable run, on local processes or Ray,
gathered in one summary table."""

from __future__ import annotations

import csv

import pytest
import yaml

from training.cli import main as train_main
from training.sweep import load_sweep, summarise

TINY = ["--steps", "300", "--start-steps", "100", "--checkpoint-every", "300", "--workers", "1"]


def _sweep(tmp_path, runs, recipe="project"):
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump({"recipe": recipe, "out": str(tmp_path / "out"), "runs": runs}))
    return path


def test_groups_are_crossed_into_named_runs(tmp_path):
    path = _sweep(tmp_path, [{"task": "trot", "states": ["full", "key"], "seed": [0, 1]}, {"task": "recovery"}])
    recipe, out, runs = load_sweep(path)
    assert recipe == "project" and out == tmp_path / "out"
    assert [r.name for r in runs] == ["trot_full_s0", "trot_full_s1", "trot_key_s0", "trot_key_s1", "recovery_full_s0"]
    # critics that see more than the actor: a run of its own, named and commanded so
    path = _sweep(tmp_path, [{"task": "recovery", "states": "key", "critic_states": [None, "full"]}], recipe="paper")
    plain, wider = load_sweep(path)[2]
    assert (plain.name, wider.name) == ("recovery_key_s0", "recovery_key_critics_full_s0")
    (tmp_path / "out").mkdir()
    rows = summarise(tmp_path / "out", [plain, wider])  # neither started: the table still tells them apart
    assert [r["critic_states"] for r in rows] == ["as the actor", "full"]
    argv = wider.argv("paper", tmp_path / "out")
    assert argv[argv.index("--critic-states") + 1] == "full" and "--critic-states" not in plain.argv("paper", tmp_path)
    # mirrored samples: a run of its own too, named, commanded and tabled so
    path = _sweep(tmp_path, [{"task": "trot", "states": "key", "mirror_fraction": [None, 0.5]}], recipe="paper")
    unmirrored, mirrored = load_sweep(path)[2]
    assert (unmirrored.name, mirrored.name) == ("trot_key_s0", "trot_key_mirror0.5_s0")
    argv = mirrored.argv("paper", tmp_path / "out")
    assert argv[argv.index("--mirror-fraction") + 1] == "0.5" and "--mirror-fraction" not in unmirrored.argv(
        "paper", tmp_path
    )
    assert [r["mirror_fraction"] for r in summarise(tmp_path / "out", [unmirrored, mirrored])] == ["none", "0.5"]
    crossq = _sweep(tmp_path, [{"task": "recovery", "states": "key", "critic_states": "full"}], recipe="crossq")
    with pytest.raises(SystemExit, match="critic_states is for SAC"):  # before any run starts, not in each run
        load_sweep(crossq)
    bad = _sweep(tmp_path, [{"task": "trot", "seeds": [0, 1]}])
    with pytest.raises(SystemExit, match="runs\\[0\\] needs task"):
        load_sweep(bad)


@pytest.mark.slow
def test_two_tiny_runs_on_a_local_ray_instance_are_gathered_in_one_summary(tmp_path):
    path = _sweep(tmp_path, [{"task": "trot", "states": "key", "seed": [0, 1], "args": TINY}])
    train_main(["sweep", str(path), "--backend", "ray", "--workers", "2"])
    out = tmp_path / "out"
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["run"] for r in rows] == ["trot_key_s0", "trot_key_s1"]
    assert all(int(r["env_steps"]) >= 300 for r in rows)
    for name in ("trot_key_s0", "trot_key_s1"):
        assert (out / name / "state.pt").exists() and (out / name / "policy" / "policy.json").exists()
    # run again: each run resumes from its checkpoint and has nothing left to do
    train_main(["sweep", str(path), "--backend", "local", "--workers", "2"])
    assert "resumed" in (out / "trot_key_s0.log").read_text()


def test_the_shipped_sweep_files_make_valid_runs():
    """Every run of a shipped sweep file is a command `a1-train train` accepts (checked without training)."""
    from pathlib import Path

    from training.cli import _run_config, build_parser

    parser, train = build_parser()
    files = sorted((Path(__file__).resolve().parents[1] / "training/sweeps").glob("*.yaml"))
    assert files
    for path in files:
        recipe, out, runs = load_sweep(path)
        for run in runs:
            args = parser.parse_args(run.argv(recipe, out))
            cfg = _run_config(train, args)
            assert (cfg.task, cfg.states, cfg.seed) == (run.task, run.states, run.seed), run.name
            assert cfg.critic_states == run.critic_states, run.name
            sigma = run.args[run.args.index("--velocity-sigma") + 1] if "--velocity-sigma" in run.args else None
            assert cfg.velocity_sigma == (None if sigma is None else float(sigma)), run.name
