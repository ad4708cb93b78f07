"""A continuation from a light state refuses a state its networks cannot mean the same thing in (another task,
layout, contact model, gait period, action mapping or learner), says which other settings the command changes, and
turns a missing or damaged file into one clear line; the light state is replaced whole or not at all."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
import torch

from training.config import RunConfig
from training.train import Trainer

ROOT = Path(__file__).resolve().parents[1]
STAGED = ROOT / "policies/scratch/trot_full_sigma05/training_state.pt"


def _saved() -> tuple[dict, RunConfig]:
    state = torch.load(STAGED, weights_only=True)
    return state, RunConfig.from_dict(json.loads(state["config"]))


def _state_with(tmp_path: Path, **changes) -> Path:
    state, cfg = _saved()
    state["config"] = json.dumps(dataclasses.replace(cfg, **changes).to_dict())
    path = tmp_path / "state.pt"
    torch.save(state, path)
    return path


@pytest.mark.parametrize(
    ("changes", "named"),
    [
        ({"contact_mode": "normalized"}, "contact_mode"),
        ({"gait_period": 1.0}, "gait_period"),
        ({"action_mapping": "bounds"}, "action_mapping"),
        ({"states": "key"}, "states"),
    ],
)
def test_a_state_whose_networks_mean_something_else_is_refused(tmp_path, changes, named):
    _, cfg = _saved()
    path = _state_with(tmp_path, **changes)
    with pytest.raises(SystemExit) as stop:
        Trainer(cfg, tmp_path / "run", "test").load_light(path)
    assert named in str(stop.value) and str(path) in str(stop.value)


def test_a_state_of_another_learner_is_refused_before_its_weights_are_read(tmp_path):
    _, cfg = _saved()
    path = _state_with(tmp_path, sac=dataclasses.replace(cfg.sac, algorithm="crossq"))
    with pytest.raises(SystemExit, match="sac.algorithm"):
        Trainer(cfg, tmp_path / "run", "test").load_light(path)


def test_other_settings_the_command_changes_are_named(tmp_path, capsys):
    _, cfg = _saved()
    path = _state_with(tmp_path, velocity_sigma=0.25, scenario="rough")
    Trainer(cfg, tmp_path / "run", "test").load_light(path)
    said = capsys.readouterr().out
    assert "scenario" in said and "velocity_sigma" in said


@pytest.mark.parametrize("damage", ["missing", "truncated", "not_a_state"])
def test_a_missing_or_damaged_state_is_one_clear_line(tmp_path, damage):
    _, cfg = _saved()
    path = tmp_path / "state.pt"
    if damage == "truncated":
        path.write_bytes(STAGED.read_bytes()[:5000])
    elif damage == "not_a_state":
        torch.save({"weights": torch.zeros(3)}, path)
    with pytest.raises(SystemExit) as stop:
        Trainer(cfg, tmp_path / "run", "test").load_light(path)
    text = str(stop.value)
    assert text.startswith("a1-train: ") and str(path) in text and "\n" not in text


def test_an_interrupted_save_leaves_the_last_light_state_whole(tmp_path, monkeypatch):
    _, cfg = _saved()
    run = tmp_path / "run"
    run.mkdir()
    (run / "state_light.pt").write_bytes(b"the last complete state")
    trainer = Trainer(cfg, run, "test")
    real_save = torch.save

    def dying_save(obj, target):  # the process dies while the light state is being written
        if Path(target).name.startswith("state_light"):
            Path(target).write_bytes(b"half")
            raise KeyboardInterrupt
        real_save(obj, target)

    monkeypatch.setattr(torch, "save", dying_save)
    with pytest.raises(KeyboardInterrupt):
        trainer.save()
    assert (run / "state_light.pt").read_bytes() == b"the last complete state"


def test_settings_a_state_predates_are_not_announced_and_a_layout_is_compared_as_inputs(tmp_path, capsys):
    """A state saved before a setting existed holds this version's default for it, which the command did not change;
    `--states full` and the full state's list of names are one layout."""
    state, cfg = _saved()
    written = json.loads(state["config"])
    written.pop("reject_self_intersecting")
    state["config"] = json.dumps(written)
    path = tmp_path / "old.pt"
    torch.save(state, path)
    assert cfg.reject_self_intersecting and not RunConfig.from_dict(written).reject_self_intersecting
    trainer = Trainer(cfg, tmp_path / "run", "test")
    trainer.load_light(path)
    assert "continuing" not in capsys.readouterr().out
    listed = dataclasses.replace(cfg, states=",".join(cfg.layout.states))
    assert listed.layout == cfg.layout and listed.states != cfg.states
    Trainer(listed, tmp_path / "run2", "test").load_light(_state_with(tmp_path))


@pytest.mark.parametrize(
    ("saved_starts", "reset", "kept"),
    [("same", False, True), ("other", False, False), (None, False, True), ("same", True, False)],
)
def test_best_is_chosen_afresh_when_the_validation_starts_that_chose_it_differ(
    tmp_path, capsys, saved_starts, reset, kept
):
    """best/ is the best mean test return over the run's validation starts; a return over other starts (the starts
    were changed in the code since it was saved, or `--reset-best`) cannot be compared with it."""
    state, cfg = _saved()
    trainer = Trainer(cfg, tmp_path / "run", "test", reset_best=reset)
    if saved_starts is None:  # a state saved before the starts were recorded
        state.pop("validation_starts", None)
    else:
        state["validation_starts"] = trainer.validation_starts if saved_starts == "same" else "0123456789abcdef"
    path = tmp_path / "state.pt"
    torch.save(state, path)
    trainer.load_light(path)
    assert (trainer.best_return == float(state["best_return"])) is kept
    assert kept or (trainer.best_return == float("-inf") and "is chosen afresh from here" in capsys.readouterr().out)
    assert trainer.light_state()["validation_starts"] == trainer.validation_starts


@pytest.mark.parametrize(("saved_starts", "kept"), [("same", True), ("other", False)])
def test_an_exact_resume_keeps_its_best_unless_its_starts_changed_whatever_reset_best_says(
    tmp_path, saved_starts, kept
):
    """A run folder's state.pt resumed by the command that began a continuation (with --reset-best) keeps its best:
    only a change of the validation starts resets it."""
    cfg = RunConfig(task="trot", states="key", replay_capacity=64, test_episodes=4)
    (tmp_path / "run").mkdir()
    first = Trainer(cfg, tmp_path / "run", "test")
    first.best_return = 1234.5
    first.save()
    if saved_starts == "other":
        state = torch.load(tmp_path / "run/state.pt", weights_only=True)
        state["validation_starts"] = "0123456789abcdef"
        torch.save(state, tmp_path / "run/state.pt")
    again = Trainer(cfg, tmp_path / "run", "test", reset_best=True)
    again.load()
    assert (again.best_return == 1234.5) is kept and (kept or again.best_return == float("-inf"))
    trainer = again
    trainer.export_policy(tmp_path / "best")  # an exported policy says which starts chose it
    made = json.loads((tmp_path / "best/policy.json").read_text())["produced_by"]
    assert made["validation_starts"] == trainer.validation_starts


def test_the_validation_starts_digest_follows_the_starts():
    from a1_core.tasks import get_task

    from training.collect import validation_starts_digest

    digests = {validation_starts_digest(get_task(t), n) for t, n in (("recovery", 4), ("trot", 4), ("trot", 3))}
    assert len(digests) == 3
    # pinned: a saved run compares its digest with one computed in another process, perhaps another version; if the
    # starts are changed on purpose, these change with them (and every saved run's best is chosen afresh)
    assert validation_starts_digest(get_task("recovery"), 4) == "f5034569fa60c3a3"
    assert validation_starts_digest(get_task("trot"), 4) == "59acc726fa120a3e"
