"""`a1-train train`'s flags take their defaults from the run's dataclasses (written once) and each sets its field."""

from __future__ import annotations

import dataclasses

import pytest

from training.cli import FLAGS, build_parser, project_config
from training.cli import main as train_main
from training.config import RunConfig


def _parse(*flags: str):
    parser, _ = build_parser()
    return project_config(parser.parse_args(["train", "--out", "RUN", *flags]))


def test_a_run_without_flags_has_the_dataclasses_defaults():
    assert _parse() == RunConfig()


def _field(cfg: RunConfig, path: str):
    return getattr(cfg.sac, path[4:]) if path.startswith("sac.") else getattr(cfg, path)


@pytest.mark.parametrize("flag", sorted(FLAGS))
def test_each_flag_sets_its_own_field_and_no_other(flag):
    path, options = FLAGS[flag]
    default = _field(RunConfig(), path)
    if "choices" in options:
        value = next(c for c in options["choices"] if c != default)
    elif flag == "mirror_fraction":
        value = 0.5  # a share: in (0, 1]
    elif options.get("type") in (int, float):
        value = options["type"](default + 2)
    else:
        value = "full" if flag == "critic_states" else "key"  # critics see at least the actor's (full) inputs
    cfg = _parse("--" + flag.replace("_", "-"), str(value))
    assert _field(cfg, path) == value
    base, changed = dataclasses.asdict(RunConfig()), dataclasses.asdict(cfg)
    differing = {k for k in base if base[k] != changed[k] and k != "sac"}
    differing |= {"sac." + k for k in base["sac"] if base["sac"][k] != changed["sac"][k]}
    # (derived: a layout other than full starts from key poses, recovery has no phase and its own discount)
    assert differing <= {path, "init_mode", "phase"} | ({"sac.discount"} if flag == "task" else set())


@pytest.mark.parametrize("recipe", ["paper", "crossq", "droq"])
def test_the_from_scratch_recipes_start_every_layout_from_the_same_random_poses(recipe):
    """Key against full must change the inputs alone: a layout-dependent default start confounded two runs
    (docs/recovery_key_init/, docs/trot_key_init/)."""
    from training.recipes import recipe_config

    for states in ("full", "key", "irrelevant"):
        assert recipe_config(recipe, task="recovery", states=states).init_mode == "random"
    assert recipe_config(recipe, task="trot", states="key", init_mode="key").init_mode == "key"  # --init still rules
    assert RunConfig(states="key").init_mode == "key"  # the project recipe (the seeded family's commands) unchanged


def test_the_run_config_holds_the_tasks_discount_so_a_resume_compares_like_with_like(tmp_path, capsys):
    """The trainer used to set the discount itself, so a fresh recovery config (0.955) differed from the saved one
    (0.995) and every resume reported a changed setting."""
    import json

    from training.continuation import resumed_config
    from training.recipes import recipe_config
    from training.run_state import STATE_FILE

    assert RunConfig(task="recovery").sac.discount == 0.995 and RunConfig(task="trot").sac.discount == 0.955
    run = tmp_path / "run"
    run.mkdir()
    (run / STATE_FILE).write_bytes(b"")  # a checkpoint exists: resume with the saved settings
    (run / "config.json").write_text(json.dumps({**RunConfig(task="recovery").to_dict(), "seed": 3}))
    fresh = recipe_config("paper", task="recovery", states="full")
    resumed_config(fresh, run)
    assert "differs in sac" not in capsys.readouterr().out  # only the seed differs


@pytest.mark.parametrize("recipe", ["project", "paper"])
def test_an_unknown_state_is_one_line_before_anything_is_made(tmp_path, recipe):
    with pytest.raises(SystemExit) as stop:
        train_main(["train", "--recipe", recipe, "--states", "joint_position,bogus", "--out", str(tmp_path / "run")])
    assert str(stop.value).startswith("a1-train: unknown feedback states ['bogus']")
    assert not (tmp_path / "run").exists()
