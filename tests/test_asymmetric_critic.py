"""Critics that see more than the actor (`--critic-states`): the actor reads its own inputs out of the critics'
observation, and what it is exported as sees exactly those values on the robot."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch
from a1_core.controller import PolicyController
from a1_core.estimator import EstimatorConfig, FeedbackEstimator
from a1_core.layouts import Layout
from a1_core.tasks import get_task
from a1_sim.config import SimConfig
from a1_sim.simulator import A1Simulator

from training.config import RunConfig
from training.recipes import paper_config, recipe_config
from training.train import Trainer


@pytest.mark.parametrize("task", ["recovery", "trot"])
def test_the_actors_values_sit_in_the_critics_observation_where_positions_in_says(task):
    """Two estimators on one robot's sensor samples, one per layout: the key layout's observation is the full
    layout's at `positions_in`, bit for bit, at every step (a gait's phase included)."""
    phase = get_task(task).kind_spec.has_gait
    key, full = Layout.named(task, phase=phase), Layout.named("full", phase=phase)
    positions = list(key.positions_in(full))
    assert len(positions) == key.size and positions == sorted(positions)
    sim = A1Simulator(SimConfig(seed=0))
    try:
        sim.reset(get_task(task).initial_pose(np.random.default_rng(0), "random"))
        config = EstimatorConfig(control_rate_hz=sim.config.control_rate_hz)
        narrow, wide = FeedbackEstimator(config, key), FeedbackEstimator(config, full)
        first = sim.read_sensors()
        pairs = [(narrow.reset(first), wide.reset(first))]
        rng = np.random.default_rng(1)
        for _ in range(20):
            targets = sim.read_sensors().joint_position + rng.uniform(-0.5, 0.5, 12)
            samples = sim.step_sampled(targets, config.samples_per_control)
            pairs.append((narrow.update(samples), wide.update(samples)))
    finally:
        sim.close()
    for narrow_obs, wide_obs in pairs:
        assert np.array_equal(narrow_obs, wide_obs[positions])


def test_a_layout_without_an_actor_input_is_refused_and_other_learners_refuse_wider_critics():
    with pytest.raises(ValueError, match="has no base_linear_velocity; add it to --critic-states"):
        paper_config(task="trot", states="key", critic_states="joint_position,gravity_vector")
    with pytest.raises(ValueError, match="critic_states is for SAC.*drop --critic-states, or use --recipe paper"):
        recipe_config("crossq", task="recovery", states="key", critic_states="full")
    for states, critics in (("kye", "full"), ("key", "fulll")):  # a misspelt name is not a missing critic input
        with pytest.raises(ValueError) as wrong:
            paper_config(task="recovery", states=states, critic_states=critics)
        assert "add it to --critic-states" not in str(wrong.value) and "unknown" in str(wrong.value)
    with pytest.raises(ValueError, match="drop --demo-steps or --critic-states"):
        RunConfig(task="recovery", states="key", critic_states="full", demo_steps=100)


@pytest.mark.slow
def test_a_run_with_full_state_critics_exports_a_key_state_policy_that_acts_as_its_actor(tmp_path):
    cfg = paper_config(task="recovery", states="key", critic_states="full", seed=2, learner_threads=2)
    cfg = replace(cfg, epoch_steps=100, start_steps=150, total_steps=350, replay_capacity=2000, test_episodes=1)
    trainer = Trainer(cfg, tmp_path / "run", "test")
    trainer.run()
    full, key = cfg.env_layout, cfg.layout
    assert trainer.buffer.obs.shape[1] == full.size and trainer.sac.critic.w1.shape[0] == full.size + 12
    assert trainer.sac.actor.obs_dim == key.size and int(trainer.sac.updates) > 0
    policy = PolicyController.load(tmp_path / "run" / "policy")
    assert policy.layout == key  # the deployed policy sees the key states alone
    stored = trainer.buffer.obs[:50]
    positions = list(cfg.actor_positions or ())
    with torch.no_grad():
        trained = trainer.sac.actor.deterministic(torch.as_tensor(stored[:, positions])).numpy()
    deployed = np.array([policy.act(obs[positions]).action for obs in stored])
    np.testing.assert_allclose(deployed, trained, atol=1e-6)


def test_the_command_line_names_the_critics_inputs_and_a_learner_that_cannot_take_them_is_one_clear_line(capsys):
    from tests.test_paper_recipe import _recipe_config_from

    flags = ["--recipe", "paper", "--task", "recovery", "--states", "key", "--critic-states", "full"]
    cfg = _recipe_config_from(flags)
    assert (cfg.critic_states, cfg.layout.size, cfg.env_layout.size) == ("full", 15, 64)
    with pytest.raises(SystemExit) as stop:
        _recipe_config_from(["--recipe", "crossq", *flags[2:]])
    assert "critic_states is for SAC" in str(stop.value)


def test_the_distillations_labelled_rollout_sees_the_teachers_state_through_the_students_inputs():
    """With the teacher acting, the labelled episode is the teacher's own rollout: its labels are the teacher's
    actions there, and the student's observations are the teacher's at the key states' positions."""
    from a1_core.poses import InitialPose
    from a1_sim.rollout import rollout

    from scripts.recovery_key_distill import ROOT, rollout_labelled

    teacher = PolicyController.load(ROOT / "policies/scratch/recovery_full")
    student = PolicyController.load(ROOT / "policies/scratch/recovery_key")
    pose = get_task("recovery").evaluation_case(0, "test")[1]
    assert isinstance(pose, InitialPose)
    obs, labels, _ = rollout_labelled(teacher, student, pose, 0.4, student_acts=False)
    reference = rollout(teacher, SimConfig(seed=0), pose, 0.4)
    positions = list(student.layout.positions_in(teacher.layout))
    np.testing.assert_array_equal(obs, np.array(reference.observations)[:, positions])
    np.testing.assert_array_equal(labels, np.array(reference.actions))


def test_a_policy_trained_with_wider_critics_is_labelled_so_wherever_the_comparison_names_its_training():
    from experiments.comparison import training_of

    meta = {"produced_by": {"algorithm": "sac", "run_config": {"recipe": "paper", "demo_steps": 0}}}
    assert training_of(meta, "recovery") == ("SAC from scratch (paper recipe)",) * 2
    meta["produced_by"]["run_config"]["critic_states"] = "full"
    assert training_of(meta, "recovery") == ("SAC from scratch (paper recipe, critics on the full state)",) * 2
    project = {"produced_by": {"run_config": {"recipe": "project", "demo_steps": 0, "critic_states": "full"}}}
    assert training_of(project, "recovery") == ("SAC (critics on the full state)",) * 2  # not plain "SAC"


def test_a_continuation_refuses_a_state_whose_critics_saw_other_inputs(tmp_path):
    from training.continuation import check_continuation

    asymmetric = paper_config(task="recovery", states="key", critic_states="full")
    plain = paper_config(task="recovery", states="key")
    for saved, here in ((asymmetric, plain), (plain, asymmetric)):
        with pytest.raises(SystemExit, match="critic inputs"):
            check_continuation(saved, saved.to_dict(), here, tmp_path / "state_light.pt")
    spelled = paper_config(task="recovery", states="key", critic_states=",".join(asymmetric.env_layout.states))
    check_continuation(asymmetric, asymmetric.to_dict(), spelled, tmp_path / "state_light.pt")  # the same inputs


def test_resuming_a_folder_with_other_inputs_is_refused_in_one_line_not_continued_as_its_own(tmp_path):
    """A folder's saved settings win over a command's changed defaults; a command for another experiment (other
    critics' inputs, here) must not be quietly resumed as the folder's run."""
    import json

    from training.continuation import resumed_config
    from training.run_state import STATE_FILE

    saved = paper_config(task="recovery", states="key", critic_states="full")
    (tmp_path / STATE_FILE).write_bytes(b"")
    (tmp_path / "config.json").write_text(json.dumps(saved.to_dict()))
    with pytest.raises(SystemExit) as stop:
        resumed_config(paper_config(task="recovery", states="key"), tmp_path)
    assert "holds a recovery/key (critics: full) run" in str(stop.value) and "use another --out" in str(stop.value)
    named = paper_config(task="recovery", states="joint_position,gravity_vector", critic_states="full")
    assert resumed_config(named, tmp_path).critic_states == "full"  # the same layouts, spelled out: resumed
