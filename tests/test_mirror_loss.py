"""The actor's mirror-symmetry loss (training/sac.py, `--mirror-loss`): the hand-written gradient is autograd's, the
loss pulls a policy towards its own mirror image, and the setting is refused where it cannot hold."""

from __future__ import annotations

import copy
import json
from dataclasses import replace

import pytest
import torch
from a1_core.tasks import get_task
from test_backprop import assert_same_gradients
from test_mirror import _batch

from training.mirror import SampleMirror
from training.recipes import paper_config
from training.sac import SAC, SACConfig


def _twins(weight: float, critic_states: str | None = None) -> tuple[SAC, SAC, SampleMirror, object]:
    """A hand-written and an autograd learner with the same weights, on the key trot's stored observations."""
    cfg = paper_config(task="trot", states="key", critic_states=critic_states, mirror_loss=weight)
    mirror = SampleMirror(cfg.env_layout, get_task("trot"), cfg.action_bounds)
    lo, hi = torch.as_tensor(cfg.action_bounds.lo), torch.as_tensor(cfg.action_bounds.hi)
    torch.manual_seed(5)
    manual = SAC(cfg.env_layout.size, lo, hi, cfg.sac, cfg.actor_positions, mirror)
    reference = SAC(cfg.env_layout.size, lo, hi, replace(cfg.sac, update_path="autograd"), cfg.actor_positions, mirror)
    reference.load_state_dict(copy.deepcopy(manual.state_dict()))
    return manual, reference, mirror, cfg


@pytest.mark.parametrize(
    "critic_states, bc_weight", [(None, 0.0), ("full", 0.0), (None, 2.0)], ids=["own_critics", "full_critics", "bc"]
)
def test_the_hand_written_symmetry_gradient_is_autograds(critic_states, bc_weight):
    manual, reference, _, cfg = _twins(3.0, critic_states)
    for learner in (manual, reference):
        learner.config = replace(learner.config, bc_weight=bc_weight)
    assert manual.config.update_path == "manual"
    with torch.no_grad():  # a policy far from its mirror image, so the symmetry term's gradient dominates
        for net in (manual.actor, reference.actor):
            net.net[0].weight.mul_(30.0)
    batch = _batch(cfg.env_layout, 96 if bc_weight else 128, seed=4)
    demo = _batch(cfg.env_layout, 32, seed=6) if bc_weight else None  # demonstration rows join the batch
    torch.manual_seed(9)
    ours = manual.update(batch, demo=demo)
    torch.manual_seed(9)
    theirs = reference.update_autograd(batch, demo=demo)
    assert ours.keys() == theirs.keys() and "symmetry" in ours and float(ours["symmetry"]) > 0.01
    for key in ours:
        torch.testing.assert_close(ours[key], theirs[key].detach(), rtol=1e-5, atol=1e-6)
    assert_same_gradients(manual.actor, reference.actor)
    assert_same_gradients(manual.critic, reference.critic)


def _distance_from_mirror_image(learner: SAC, mirror: SampleMirror, obs: torch.Tensor) -> float:
    with torch.no_grad():
        own = learner.actor.deterministic(obs)
        other = mirror.joints(learner.actor.deterministic(mirror.observations(obs)))
        return float(((own - other) * 0.5 * learner.action_span).square().sum(-1).mean())


def test_the_symmetry_loss_pulls_the_policy_towards_its_own_mirror_image():
    """The same updates on the same batch, with and without the loss: the smoothing loss alone brings the policy
    somewhat nearer its mirror image (both pull towards the measured joint positions); with the symmetry loss it
    comes more than ten times nearer still (a sign error in either pass's gradient would push it away)."""
    measured = {}
    for weight in (0.0, 5.0):
        learner, _, mirror, cfg = _twins(weight)
        batch = _batch(cfg.env_layout, 128, seed=4)
        with torch.no_grad():
            learner.actor.net[0].weight.mul_(30.0)
        before = _distance_from_mirror_image(learner, mirror, batch.obs)
        for _ in range(150):
            learner.update(batch)
        measured[weight] = _distance_from_mirror_image(learner, mirror, batch.obs) / before
    assert measured[5.0] < 0.1 * measured[0.0], measured


def test_the_symmetry_loss_is_a_recipe_setting_refused_where_it_cannot_hold():
    from test_paper_recipe import _recipe_config_from

    cfg = _recipe_config_from(["--recipe", "paper", "--task", "trot", "--mirror-loss", "2"])
    assert (cfg.recipe, cfg.sac.mirror_loss, cfg.sac.update_path) == ("paper", 2.0, "manual")
    assert _recipe_config_from(["--recipe", "paper"]).sac.mirror_loss == 0.0
    for recipe in ("crossq", "droq"):
        with pytest.raises(SystemExit, match=f"mirror_loss is for SAC, not {recipe}: drop --mirror-loss"):
            _recipe_config_from(["--recipe", recipe, "--task", "trot", "--mirror-loss", "1"])
    for weight in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=f"mirror_loss {weight} is not a finite weight >= 0"):
            paper_config(task="trot", states="key", mirror_loss=weight)
    for phase in (True, False):  # the reward reads the gallop's schedule whether or not the policy sees its phase
        for setting in ({"mirror_loss": 1.0}, {"mirror_fraction": 0.5}):
            with pytest.raises(ValueError, match="task 'gallop': no phase shift .*--mirror-loss"):
                paper_config(task="gallop", states="full", phase=phase, **setting)
    with pytest.raises(ValueError, match="mirror_loss needs the mirror"):
        SAC(10, -torch.ones(12), torch.ones(12), SACConfig(mirror_loss=1.0))


def test_a_command_that_adds_the_symmetry_loss_is_another_experiment_not_a_resume(tmp_path):
    from training.continuation import resumed_config
    from training.run_state import STATE_FILE

    plain = paper_config(task="trot", states="key", velocity_sigma=0.5)
    (tmp_path / STATE_FILE).write_bytes(b"")
    (tmp_path / "config.json").write_text(json.dumps(plain.to_dict()))
    symmetric = paper_config(task="trot", states="key", velocity_sigma=0.5, mirror_loss=1.0)
    asked = r"holds a trot/key run and this command asks for a trot/key \(mirror loss 1\)"
    with pytest.raises(SystemExit, match=asked):
        resumed_config(symmetric, tmp_path)
    legacy = plain.to_dict()
    del legacy["sac"]["mirror_loss"]  # a run started before the setting existed resumes as it ran
    (tmp_path / "config.json").write_text(json.dumps(legacy))
    assert resumed_config(plain, tmp_path).sac.mirror_loss == 0.0


def test_the_comparison_and_the_sweep_name_the_symmetry_loss(tmp_path):
    from test_sweep import _sweep

    from experiments.comparison import training_of
    from training.sweep import load_sweep

    run_config = paper_config(task="trot", states="key", mirror_loss=1.0).to_dict()
    meta = {"produced_by": {"run_config": run_config, "algorithm": "sac"}}
    assert training_of(meta, "trot") == ("SAC from scratch (paper recipe, mirror-symmetry loss 1)",) * 2
    path = _sweep(tmp_path, [{"task": "trot", "states": "key", "mirror_loss": [None, 1.0]}], recipe="paper")
    _, _, (plain, symmetric) = load_sweep(path)
    assert (plain.name, symmetric.name) == ("trot_key_s0", "trot_key_symmetry1_s0")
    argv = symmetric.argv("paper", tmp_path)
    assert argv[argv.index("--mirror-loss") + 1] == "1" and "--mirror-loss" not in plain.argv("paper", tmp_path)


def test_a_light_continuation_that_adds_the_symmetry_loss_says_so(tmp_path, capsys):
    """A state from before the setting existed holds no mirror_loss: the notice still names it."""
    from training.continuation import check_continuation

    saved = paper_config(task="trot", states="key", velocity_sigma=0.5)
    written = saved.to_dict()
    del written["sac"]["mirror_loss"]
    here = paper_config(task="trot", states="key", velocity_sigma=0.5, mirror_loss=1.0)
    check_continuation(saved, written, here, tmp_path / "state_light.pt")
    assert "with this command's sac.mirror_loss (the state's differ)" in capsys.readouterr().out
