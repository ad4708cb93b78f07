"""`--recipe paper`: the authors' action mapping, reward and loop, and a run that resumes exactly."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
import torch
from a1_core import convention as cv
from a1_core.actions import PAPER_HIP_PITCH_FLOOR, ActionBounds
from a1_core.checkpoint import PolicyMetadata, load_policy, save_policy
from a1_core.controller import PolicyController
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.network import GaussianActor
from a1_core.sensors import GroundTruth
from a1_core.tasks import get_task
from safetensors.torch import load_file

from training.cli import main as train_main
from training.env import make_env
from training.recipes import paper_config, recipe_config
from training.rewards import StepContext, paper_reward
from training.sac import SAC
from training.train import Trainer


def test_paper_mapping_spans_the_full_range_then_clips_hip_roll_and_pitch():
    bounds = ActionBounds.full_range_clipped(0.087)
    top, middle, bottom = (bounds.to_joint_targets(np.full(12, a)) for a in (1.0, 0.0, -1.0))
    assert np.allclose(top[0::3], 0.087) and np.allclose(bottom[0::3], -0.087)  # hip roll saturates
    assert np.allclose(top[1::3], cv.JOINT_UPPER[1]) and np.allclose(bottom[1::3], PAPER_HIP_PITCH_FLOOR)
    assert np.allclose(middle[2::3], (cv.JOINT_LOWER[2] + cv.JOINT_UPPER[2]) / 2)  # the knee's mid-range
    small = bounds.to_joint_targets(np.full(12, 0.05))  # inside the clip: the full-range map itself
    assert np.allclose(small[0::3], 0.05 * cv.JOINT_UPPER[0])
    assert ActionBounds.from_dict(bounds.to_dict()) == bounds


def test_policy_folder_keeps_the_clip_and_the_deployed_controller_applies_it(tmp_path):
    bounds = ActionBounds.full_range_clipped(0.087)
    layout = Layout.named("trot")
    actor = GaussianActor(layout.size)
    with torch.no_grad():
        actor.net[-1].weight.zero_()
        actor.net[-1].bias.fill_(5.0)  # tanh(5) ~ 1: every joint at the top of its map
    metadata = PolicyMetadata("trot", layout, bounds, EstimatorConfig())
    save_policy(tmp_path / "p", actor, metadata)
    loaded_actor, loaded = load_policy(tmp_path / "p")
    assert loaded.action_bounds == bounds
    targets = PolicyController(loaded_actor, loaded).act(np.zeros(layout.size)).joint_targets
    assert np.allclose(targets[0::3], 0.087, atol=1e-6)


def _truth(**changes) -> GroundTruth:
    feet = np.array([[0.18, 0.13, 0.02], [0.18, -0.13, 0.02], [-0.18, 0.13, 0.02], [-0.18, -0.13, 0.02]])
    fields = dict(
        stamp=0.0,
        base_position=np.array([0.0, 0.0, 0.3]),
        base_orientation=np.array([0.0, 0.0, 0.0, 1.0]),
        base_linear_velocity=np.array([0.5, 0.0, 0.0]),
        base_angular_velocity=np.zeros(3),
        foot_positions=feet,
        foot_velocities=np.zeros((4, 3)),
        foot_contacts=np.ones(4, dtype=bool),
        body_ground_contact=False,
    )
    return GroundTruth(**(fields | changes))


class _Raw:
    joint_velocity = np.zeros(12)
    joint_torque = np.zeros(12)


def _context(truth: GroundTruth, step: int = 0) -> StepContext:
    return StepContext(_Raw(), truth, truth.foot_velocities, step, 0.48, 25.0)  # type: ignore[arg-type]


def test_paper_gait_reward_is_ten_and_a_half_at_best_and_each_term_falls_to_a_hundredth_at_its_scale():
    trot = get_task("trot")
    best, terms = paper_reward(trot, _context(_truth()))  # phase 0: all four feet down, as scheduled
    assert terms["imitation"] == 1.0 and best == pytest.approx(10.5)
    slow, slow_terms = paper_reward(trot, _context(_truth(base_linear_velocity=np.array([0.25, 0.0, 0.0]))))
    assert slow_terms["velocity_x"] == pytest.approx(0.01)
    assert best - slow == pytest.approx(0.5 * 10 / 28 * 8 * 0.99)  # weight 8 of 28 on forward speed
    mistimed, mistimed_terms = paper_reward(trot, _context(_truth(), step=3))  # phase 0.25: only FL and RR down
    assert mistimed_terms["imitation"] == 0.0 and mistimed == pytest.approx(best - 5.0)
    fallen_reward, _ = paper_reward(trot, _context(_truth(body_ground_contact=True)))
    assert fallen_reward == pytest.approx(best - 0.5)


def test_the_velocity_scale_chosen_on_the_command_line_reaches_the_reward():
    trot = get_task("trot")
    half_speed = _context(_truth(base_linear_velocity=np.array([0.0, 0.0, 0.0])))  # 0.5 m/s short of 0.5
    _, authors = paper_reward(trot, half_speed)
    _, text = paper_reward(trot, half_speed, velocity_sigma=0.5)
    assert authors["velocity_x"] == pytest.approx(math.exp(math.log(0.01) * 4.0))  # 0.5 / 0.25 = 2 scales out
    assert text["velocity_x"] == pytest.approx(0.01)  # one scale out
    cfg = _recipe_config_from(["--recipe", "paper", "--velocity-sigma", "0.5"])
    env = make_env(cfg, seed=0)
    try:
        assert cfg.velocity_sigma == 0.5 and env.velocity_sigma == 0.5
    finally:
        env.close()
    with pytest.raises(SystemExit, match="--velocity-sigma"):
        train_main(["train", "--velocity-sigma", "0.5", "--out", "/nonexistent/run"])


def _recipe_config_from(flags: list[str]):
    """The RunConfig `a1-train train FLAGS` would run, without running it."""
    captured = {}

    class Capture:
        def __init__(self, cfg, *args, **kwargs):
            captured["cfg"] = cfg

        def run(self):
            pass

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("training.train.Trainer", Capture)
        train_main(["train", *flags, "--out", "/nonexistent/run"])
    return captured["cfg"]


def test_paper_recovery_reward_is_twelve_standing_and_has_no_imitation_term():
    recovery = get_task("recovery")
    standing, terms = paper_reward(recovery, _context(_truth(base_linear_velocity=np.zeros(3))))
    assert standing == pytest.approx(12.0) and "imitation" not in terms
    backwards, _ = paper_reward(recovery, _context(_truth(base_linear_velocity=np.array([-1.0, 0.0, 0.0]))))
    assert standing - backwards == pytest.approx(10 / 22 * 0.99)  # only backwards motion costs (scale 1 m/s)


def test_paper_sac_keeps_the_temperature_in_bounds_and_initialises_small():
    cfg = paper_config(task="trot", states="key")
    sac = SAC(10, torch.full((12,), -1.0), torch.full((12,), 1.0), cfg.sac)
    assert isinstance(sac.actor_opt, torch.optim.AdamW) and isinstance(sac.critic_opt, torch.optim.AdamW)
    last = sac.actor.net[-1].weight.detach()
    assert float(last.std()) == pytest.approx(0.01 * 0.88, rel=0.1)  # a normal cut at 2 std keeps 0.88 of it
    assert float(last.abs().max()) <= 0.02 + 1e-7
    assert float(sac.critic.w1.detach().std()) == pytest.approx(math.sqrt(2.0 / 22) * 0.88, rel=0.1)
    batch_size = 128
    from training.replay import ReplayBuffer

    buffer = ReplayBuffer(batch_size, 10)
    rng = np.random.default_rng(0)
    n = batch_size
    buffer.add_many(
        obs=rng.normal(size=(n, 10)).astype("f"),
        action=rng.uniform(-1, 1, (n, 12)).astype("f"),
        reward=rng.random(n).astype("f"),
        next_obs=rng.normal(size=(n, 10)).astype("f"),
        done=np.zeros(n, "f"),
        joint_position=rng.normal(size=(n, 12)).astype("f"),
        velocity=np.zeros((n, 3), "f"),
    )
    with torch.no_grad():
        sac.log_alpha.fill_(4.0)  # alpha e^4 = 55
    sac.update(buffer.sample(batch_size))
    assert float(sac.log_alpha.detach().exp()) == pytest.approx(5.0)
    with torch.no_grad():
        sac.log_alpha.fill_(-12.0)
    sac.update(buffer.sample(batch_size))
    assert float(sac.log_alpha.detach().exp()) == pytest.approx(0.001)


def test_paper_recipe_refuses_the_flags_it_fixes(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        train_main(["train", "--recipe", "paper", "--demo-steps", "100", "--out", str(tmp_path / "run")])
    assert "--recipe paper fixes --demo-steps" in str(stop.value)
    assert not (tmp_path / "run").exists()


def _small(total: int, overlap: bool = False, recipe: str = "paper", **extra: Any):
    """The paper (or crossq) recipe shrunk to seconds: 100-step epochs, one test episode; `extra`: more of the
    recipe's free settings (critic_states, mirror_fraction, mirror_loss)."""
    threads = 1 if overlap else 2
    ratio = {"updates_per_step": 2} if recipe == "droq" else {}  # DroQ's ratio, small for seconds
    cfg = recipe_config(
        recipe, task="trot", states="key", seed=3, learner_threads=threads, epoch_overlap=overlap, **ratio, **extra
    )
    if recipe == "crossq":
        cfg = replace(cfg, sac=replace(cfg.sac, renorm_warmup=100))  # both legs cross the end of the warm-up
    return replace(
        cfg,
        epoch_steps=100,
        start_steps=150,
        total_steps=total,
        replay_capacity=2000,
        checkpoint_every=10_000,
        test_episodes=1,
    )


def _log_rows(run) -> list[dict[str, str]]:
    with open(run / "log.csv", newline="") as f:
        return [
            {k: v for k, v in row.items() if k not in ("env_steps_per_s", "collect_s", "update_s", "wall_s")}
            for row in csv.DictReader(f)
        ]


def _terms_rows(run) -> list[dict[str, str]]:
    with open(run / "reward_terms.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
@pytest.mark.parametrize("recipe", ["paper", "crossq", "droq"])
def test_a_short_run_of_each_recipe_from_scratch_raises_the_trots_return(tmp_path, recipe):
    """End to end on the real task (trot, full state, 8000 steps, one to three minutes each): environment, replay,
    updates and the exported policy together. The first two epochs act at random (the start steps); after six
    epochs of learning the episodes of the stochastic policy score well above them: at random the robot falls
    within half a second, and a policy that stays up longer is paid for every step it does. DroQ runs at one update
    per step here, its critics' dropout and layer norm included (its ratio of 2 was the suite's slowest test, over
    four minutes; the resume test below keeps that ratio)."""
    cfg = recipe_config(
        recipe, task="trot", states="full", seed=3, learner_threads=1, epoch_overlap=True, velocity_sigma=0.5,
        **({"updates_per_step": 1} if recipe == "droq" else {}),
    )  # fmt: skip
    if recipe == "crossq":
        cfg = replace(cfg, sac=replace(cfg.sac, renorm_warmup=1000))
    cfg = replace(
        cfg, epoch_steps=1000, start_steps=1000, total_steps=8000, replay_capacity=20_000, checkpoint_every=100_000,
        test_episodes=1,
    )  # fmt: skip
    Trainer(cfg, tmp_path / "run", "test").run()
    rows = _log_rows(tmp_path / "run")
    returns = [float(r["return_mean"]) for r in rows]
    assert len(rows) == 8 and [int(r["updates"]) for r in rows[:1]] == [0]
    at_random, learned = np.mean(returns[:2]), np.mean(returns[-3:])
    assert learned > 1.5 * at_random, returns


@pytest.mark.slow
@pytest.mark.parametrize(
    "overlap, recipe, extra",
    [
        (False, "paper", {}),
        (True, "paper", {}),
        (True, "crossq", {}),
        (True, "droq", {}),
        (True, "paper", {"critic_states": "full"}),
        (True, "paper", {"mirror_fraction": 0.5}),
        (True, "paper", {"mirror_loss": 1.0}),
    ],
    ids=["alternating", "overlapped", "crossq", "droq", "full_state_critics", "mirrored", "symmetry_loss"],
)
def test_a_stopped_and_resumed_paper_run_equals_the_uninterrupted_one(tmp_path, overlap, recipe, extra):
    straight, interrupted = tmp_path / "straight", tmp_path / "interrupted"
    Trainer(_small(450, overlap, recipe, **extra), straight, "test").run()
    # stops (and saves) after the epoch past 250, then resumes from state.pt
    Trainer(_small(250, overlap, recipe, **extra), interrupted, "test").run()
    first_leg = len(_log_rows(interrupted))
    Trainer(_small(450, overlap, recipe, **extra), interrupted, "test").run()
    rows = _log_rows(interrupted)
    assert 1 < first_leg < len(rows) and int(rows[-1]["updates"]) > 0
    assert rows == _log_rows(straight)
    # each reward term's learning curve: one row per epoch, the same whether or not the run was stopped
    terms = _terms_rows(interrupted)
    assert terms == _terms_rows(straight) and len(terms) == len(rows)
    assert [t["env_steps"] for t in terms] == [r["env_steps"] for r in rows]
    names = set(terms[0]) - {"env_steps", "epoch"}
    assert {"velocity_x", "imitation", "orientation"} <= names
    assert all(0.0 <= float(t[n]) <= 1.0 for t in terms for n in names)
    a, b = (load_file(str(run / "policy" / "policy.safetensors")) for run in (straight, interrupted))
    assert all(torch.equal(a[name], b[name]) for name in a)
    assert (straight / "best" / "policy.json").is_file()
    produced_by = json.loads((straight / "policy" / "policy.json").read_text())["produced_by"]
    assert (produced_by["recipe"], produced_by["algorithm"]) == (recipe, "sac" if recipe == "paper" else recipe)


@pytest.mark.parametrize("overlap", [False, True], ids=["alternating", "overlapped"])
def test_best_states_the_steps_at_which_its_weights_were_made(tmp_path, overlap):
    """The test episodes of an epoch run the weights of its start; best/ says how far training had come then (the
    log row before the best test return), not where the epoch ended."""
    Trainer(_small(450, overlap), tmp_path / "run", "test").run()
    rows = _log_rows(tmp_path / "run")
    returns = [float(r["test_return"]) for r in rows]
    best = returns.index(max(returns))  # the first epoch with the highest test return exported last
    made_by = json.loads((tmp_path / "run" / "best" / "policy.json").read_text())["produced_by"]
    before = rows[best - 1] if best else {"env_steps": "0", "updates": "0"}
    assert (made_by["env_steps"], made_by["updates"]) == (int(before["env_steps"]), int(before["updates"]))
    assert made_by["env_steps"] < int(rows[best]["env_steps"]) and made_by["test_epoch"] == int(rows[best]["epoch"])
    # the staged README quotes that epoch's test return, and the steps of the weights
    import sys

    from scripts import stage_run

    argv = sys.argv
    try:
        sys.argv = ["stage_run", str(tmp_path / "run"), str(tmp_path / "staged")]
        stage_run.main()
    finally:
        sys.argv = argv
    text = " ".join((tmp_path / "staged" / "README.md").read_text().split())
    test_row = rows[best]
    assert (
        f"best mean test return {float(test_row['test_return']):.1f}, after epoch {test_row['epoch']}'s tests, of the "
        f"weights made after epoch {int(test_row['epoch']) - 1}, at {made_by['env_steps']} steps)" in text
    )
    if overlap:
        return
    # staged from what `a1-train select` chose on the validation starts instead: the README says which, and on
    # what; staging best/ again drops the selection, which no longer describes the staged policy
    from training.select import select

    chosen = select(tmp_path / "run", episodes=1, duration=0.5)["selected"]
    try:
        sys.argv = ["stage_run", str(tmp_path / "run"), str(tmp_path / "staged"), "--policy", "selected"]
        stage_run.main()
        text = " ".join((tmp_path / "staged" / "README.md").read_text().split())
        assert f"The policy here is the run's `selected/`: its `{chosen['policy']}` policy" in text
        assert f"met the criterion {chosen['successes']}/1 (`selection.json`)" in text and "`best/` (best" not in text
        assert "validation starts of 0.5 s" in text and "--policy selected`" in text  # its own restage command
        assert (tmp_path / "staged" / "selection.json").is_file()
        for name in ("policy.json", "policy.safetensors"):  # the weights it describes
            assert (tmp_path / "staged" / name).read_bytes() == (tmp_path / "run" / "selected" / name).read_bytes()
        made = json.loads((tmp_path / "run" / "selected" / "policy.json").read_text())["produced_by"]["env_steps"]
        assert f"policy, made at {made} steps" in text
        sys.argv = ["stage_run", str(tmp_path / "run"), str(tmp_path / "staged")]
        stage_run.main()
        assert not (tmp_path / "staged" / "selection.json").exists()
    finally:
        sys.argv = argv


@pytest.mark.slow
def test_a_run_killed_before_its_first_checkpoint_writes_its_logs_afresh(tmp_path):
    """No state.pt yet, only the rows the killed attempt logged: running the command again starts the logs over."""
    import shutil

    straight, again = tmp_path / "straight", tmp_path / "again"
    Trainer(_small(250, False, "paper"), straight, "test").run()
    again.mkdir()
    for name in ("log.csv", "reward_terms.csv"):
        shutil.copy(straight / name, again / name)
    Trainer(_small(250, False, "paper"), again, "test").run()
    assert _log_rows(again) == _log_rows(straight) and _terms_rows(again) == _terms_rows(straight)


def test_random_start_poses_with_a_leg_inside_the_body_are_drawn_again():
    from training.env import make_env

    cfg = paper_config(task="recovery", states="full")
    env = make_env(cfg, 0)
    try:
        drawn = [env._draw_pose("random") for _ in range(40)]
        assert not any(env.sim.pose_self_contacts(pose) for pose in drawn)
        env.reject_self_intersecting = False  # as runs started before the check: some do intersect
        assert any(env.sim.pose_self_contacts(env._draw_pose("random")) for _ in range(40))
    finally:
        env.close()


def test_a_run_folder_resumes_with_the_settings_it_started_with(tmp_path):
    import json

    from training.continuation import resumed_config
    from training.run_state import STATE_FILE

    started = _small(450)
    legacy = started.to_dict()
    del legacy["reject_self_intersecting"]  # a run started before the field existed
    (tmp_path / "config.json").write_text(json.dumps(legacy))
    (tmp_path / STATE_FILE).write_bytes(b"")
    later = replace(started, total_steps=900, epoch_steps=300)  # today's command, with a changed default
    resumed = resumed_config(later, tmp_path, total_steps=900)
    assert resumed.total_steps == 900 and resumed.epoch_steps == started.epoch_steps
    assert resumed_config(later, tmp_path).total_steps == started.total_steps  # no --steps: the run's own
    assert resumed.reject_self_intersecting is False  # it keeps starting as it did
    assert resumed_config(later, tmp_path / "fresh") is later


def test_droq_takes_its_update_to_data_ratio_from_the_command_line_and_paper_refuses_it():
    cfg = _recipe_config_from(["--recipe", "droq", "--updates-per-step", "5"])
    assert (cfg.recipe, cfg.updates_per_step, cfg.sac.policy_delay) == ("droq", 5.0, 5)
    assert _recipe_config_from(["--recipe", "droq"]).updates_per_step == 20.0
    with pytest.raises(SystemExit, match="--recipe paper fixes --updates-per-step"):
        train_main(["train", "--recipe", "paper", "--updates-per-step", "5", "--out", "/nonexistent/run"])


def test_runs_saved_before_the_autograd_default_resume_on_the_update_they_ran():
    from training.config import RunConfig

    saved = RunConfig().to_dict()
    del saved["sac"]["update_path"]  # a config.json written before the setting existed
    assert RunConfig.from_dict(saved).sac.update_path == "manual"
    assert RunConfig.from_dict(RunConfig().to_dict()).sac.update_path == "autograd"
    assert recipe_config("paper", task="trot").sac.update_path == "manual"  # the tested fast path
