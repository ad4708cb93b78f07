"""The left-right mirror (a1_core/mirror.py, training/mirror.py): each state's mirror is what the simulator reports
for the mirrored robot, the phase moves by the shift that maps each gait's contact schedule onto its mirror image,
and mirrored replay samples are drawn reproducibly and refused where they would be wrong."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch
from a1_core import convention as cv
from a1_core.actions import ActionBounds
from a1_core.kinematics import foot_positions_base
from a1_core.layouts import Layout
from a1_core.mirror import observation_mirror, phase_shift
from a1_core.poses import InitialPose
from a1_core.states import FEEDBACK_STATES, phase_vector
from a1_core.tasks import TASKS, get_task, reference_contact

from training.env import make_env
from training.mirror import BatchMirror
from training.recipes import paper_config
from training.replay import Batch


def test_each_gait_mirrors_by_the_shift_that_swaps_its_pairs():
    """Trot and pace: the mirror swaps the stance pairs, half a cycle on; the bound's front and rear pairs are their
    own mirror images; the gallop's lead leg changes, so nothing maps it."""
    shifts = {name: phase_shift(task.contact_schedule) for name, task in TASKS.items() if task.contact_schedule}
    assert shifts == {"trot": 0.5, "pace": 0.5, "bound": 0.0, "gallop": None}
    for gait in ("trot", "pace", "bound"):
        for phi in np.linspace(0.0, 1.0, 97, endpoint=False):
            stance = reference_contact(gait, phi)
            assert np.array_equal(stance[list(cv.LEG_MIRROR)], reference_contact(gait, phi + shifts[gait]))


def test_the_phase_input_of_the_mirror_is_the_phase_half_a_trot_cycle_on():
    trot = get_task("trot")
    layout = Layout(("gravity_vector",), phase=True)
    matrix = observation_mirror(layout, trot)
    for step in range(12):
        now = np.concatenate([[0.1, 0.2, -0.97], phase_vector(step, 0.48, 25.0)])
        later = phase_vector(step, 0.48, 25.0) @ np.array([[-1.0, 0.0], [0.0, -1.0]])  # 2 pi phi + pi
        assert np.allclose(matrix @ now, np.concatenate([[0.1, -0.2, -0.97], later]))
    bound = observation_mirror(Layout(("gravity_vector",), phase=True), get_task("bound"))
    assert np.allclose(bound[3:, 3:], np.eye(2))  # the bound's pairs are their own mirror images: no shift


def test_every_state_mirrors_by_a_signed_permutation_that_undoes_itself():
    for state in FEEDBACK_STATES:
        index, signs = np.array(state.mirror.index), np.array(state.mirror.signs)
        assert sorted(index.tolist()) == list(range(state.size)) and set(np.abs(signs)) == {1.0}, state.name
        values = np.arange(1.0, state.size + 1.0)
        once = signs * values[index]
        assert np.array_equal(signs * once[index], values), state.name


def test_the_joint_mirror_puts_the_feet_where_the_mirror_image_of_the_robot_has_them():
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(cv.JOINT_LOWER, cv.JOINT_UPPER)
        feet = foot_positions_base(q)
        mirrored_feet = foot_positions_base(cv.mirror_joints(q))
        assert np.allclose(mirrored_feet, feet[list(cv.LEG_MIRROR)] * [1.0, -1.0, 1.0], atol=1e-12)


def _mirrored_pose(pose: InitialPose) -> InitialPose:
    return replace(pose, roll=-pose.roll, yaw=-pose.yaw, y=-pose.y, joints=cv.mirror_joints(pose.joints))


def test_the_simulated_mirror_image_of_a_run_reads_as_its_mirrored_states_and_earns_its_reward():
    """The robot, and the robot started in the mirrored pose and sent the mirrored actions, for 1 s: every state of
    the second is the first's mirrored (up to what the trunk's 2 mm lateral centre-of-mass offset in the URDF and
    the contact solver make of it), and every reward term but imitation agrees. Both robots share the phase here, so
    the mirrored phase input and the imitation term are held by the contact schedules instead (the first test)."""
    cfg = paper_config(task="trot", states="full", phase=False, velocity_sigma=0.5, seed=0)
    envs = [make_env(cfg, seed=0), make_env(cfg, seed=0)]
    pose = InitialPose(height=0.3, roll=0.05, pitch=-0.03, yaw=0.2, joints=cv.NOMINAL_POSE + [0.05, 0.1, -0.1] * 4)
    for env, start in zip(envs, (pose, _mirrored_pose(pose)), strict=True):
        env.reset(seed=0, options={"pose": start})
    matrix = observation_mirror(cfg.env_layout, get_task("trot"))
    rng = np.random.default_rng(1)
    stand = cfg.action_bounds.to_action(cv.NOMINAL_POSE)
    for step in range(25):
        action = stand + rng.normal(0.0, 0.03, 12)  # turns it at up to about 0.6 rad/s
        (obs, _, _, _, info), (obs_m, _, _, _, info_m) = (
            env.step(a) for env, a in zip(envs, (action, cv.mirror_joints(action)), strict=True)
        )
        assert np.max(np.abs(obs_m - matrix @ obs)) < 0.01, step
        terms = {k: v for k, v in info["terms"].items() if k != "imitation"}
        assert terms == pytest.approx({k: info_m["terms"][k] for k in terms}, abs=0.02), step
    for env in envs:
        env.close()


def _batch(layout: Layout, n: int, seed: int = 0) -> Batch:
    g = torch.Generator().manual_seed(seed)
    return Batch(
        obs=torch.randn(n, layout.size, generator=g),
        action=torch.randn(n, 12, generator=g),
        reward=torch.randn(n, generator=g),
        next_obs=torch.randn(n, layout.size, generator=g),
        done=(torch.rand(n, generator=g) < 0.1).float(),
        joint_position=torch.randn(n, 12, generator=g),
        velocity=torch.randn(n, 3, generator=g),
    )


def test_mirrored_batches_are_drawn_from_the_generator_and_keep_rewards():
    cfg = paper_config(task="trot", states="key", critic_states="full", mirror_fraction=0.5)
    mirror = BatchMirror(cfg.env_layout, get_task("trot"), cfg.action_bounds, 0.5)
    batch = _batch(cfg.env_layout, 4000)
    first = mirror.apply(batch, np.random.default_rng(7))
    chosen = torch.from_numpy(np.random.default_rng(7).random(4000) < 0.5)  # the rows the generator draws
    mirrored = mirror.mirrored(batch)
    for name in ("obs", "next_obs", "action", "joint_position", "velocity"):
        assert torch.equal(getattr(first, name)[chosen], getattr(mirrored, name)[chosen]), name
        assert torch.equal(getattr(first, name)[~chosen], getattr(batch, name)[~chosen]), name
    assert not torch.equal(mirror.apply(batch, np.random.default_rng(8)).obs, first.obs)  # another draw, other rows
    changed = (first.obs != batch.obs).any(1)
    assert torch.equal(changed, chosen) and 0.45 < float(changed.float().mean()) < 0.55
    assert torch.equal(first.reward, batch.reward) and torch.equal(first.done, batch.done)
    twice = mirror.mirrored(mirror.mirrored(batch))
    for name in ("obs", "next_obs", "action", "joint_position", "velocity"):
        assert torch.allclose(getattr(twice, name), getattr(batch, name), atol=1e-6), name
    assert torch.equal(first.action[changed][:, 0], -batch.action[changed][:, 3])  # FL hip roll <- -FR hip roll
    assert torch.equal(first.velocity[changed][:, 1], -batch.velocity[changed][:, 1])


def test_a_gait_without_a_mirror_image_or_actions_that_do_not_mirror_are_refused():
    with pytest.raises(ValueError, match="task 'gallop': no phase shift maps .*drop --mirror-fraction"):
        paper_config(task="gallop", states="full", mirror_fraction=0.5)
    lopsided = ActionBounds(tuple((cv.JOINT_LOWER + [0.1, 0.0, 0.0] * 4).tolist()), tuple(cv.JOINT_UPPER.tolist()))
    with pytest.raises(ValueError, match="action bounds are not left-right symmetric"):
        BatchMirror(Layout.named("full"), get_task("recovery"), lopsided, 0.5)
    full = ActionBounds.full_range_clipped(0.087)  # the paper's trot mapping: symmetric, so it mirrors
    BatchMirror(Layout.named("full"), get_task("recovery"), full, 0.5)
    clip_lower = np.array(full.clip_lower)
    clip_lower[3] = -0.05  # FR hip roll clipped at -0.05 rad, FL's at -0.087
    lopsided_clip = ActionBounds(full.lower, full.upper, tuple(clip_lower.tolist()), full.clip_upper)
    with pytest.raises(ValueError, match="action clip are not left-right symmetric"):
        BatchMirror(Layout.named("full"), get_task("recovery"), lopsided_clip, 0.5)
    with pytest.raises(ValueError, match=r"mirror_fraction 1.5 is not in \(0, 1\]"):
        paper_config(task="trot", states="key", mirror_fraction=1.5)
    paper_config(task="recovery", states="key", mirror_fraction=0.5)  # no phase: nothing to shift
    with_phase = paper_config(task="recovery", states="key", phase=True, mirror_fraction=0.5)  # a phase nothing reads
    assert np.allclose(observation_mirror(with_phase.env_layout, get_task("recovery"))[-2:, -2:], np.eye(2))


def test_a_command_that_adds_or_drops_mirroring_is_another_experiment_not_a_resume(tmp_path):
    import json

    from training.continuation import resumed_config
    from training.run_state import STATE_FILE

    plain = paper_config(task="trot", states="key", velocity_sigma=0.5)
    (tmp_path / STATE_FILE).write_bytes(b"")
    (tmp_path / "config.json").write_text(json.dumps(plain.to_dict()))
    with pytest.raises(SystemExit, match=r"holds a trot/key run and this command asks for a trot/key \(mirrored share"):
        resumed_config(replace(plain, mirror_fraction=0.5), tmp_path)
    legacy = plain.to_dict()
    del legacy["mirror_fraction"]  # a run started before the setting existed resumes as it ran
    (tmp_path / "config.json").write_text(json.dumps(legacy))
    assert resumed_config(plain, tmp_path).mirror_fraction == 0.0


def test_the_comparison_says_a_policy_was_trained_on_mirrored_samples():
    from experiments.comparison import training_of

    run_config = paper_config(task="trot", states="key", mirror_fraction=0.5).to_dict()
    meta = {"produced_by": {"run_config": run_config, "algorithm": "sac"}}
    assert training_of(meta, "trot") == ("SAC from scratch (paper recipe, 0.5 of each batch mirrored)",) * 2


def test_the_paper_recipe_takes_the_mirrored_share_from_the_command_line():
    from test_paper_recipe import _recipe_config_from

    cfg = _recipe_config_from(["--recipe", "paper", "--task", "trot", "--mirror-fraction", "0.5"])
    assert (cfg.recipe, cfg.mirror_fraction) == ("paper", 0.5)
    assert _recipe_config_from(["--recipe", "paper"]).mirror_fraction == 0.0


def test_the_trainer_mirrors_its_replay_batches_with_the_buffers_generator(tmp_path):
    from training.train import Trainer

    cfg = replace(paper_config(task="trot", states="key", mirror_fraction=0.5), replay_capacity=1000, total_steps=1000)
    trainer = Trainer(cfg, tmp_path / "run", "test")
    stored = _batch(cfg.env_layout, 500, seed=3)
    trainer.buffer.add_many(**{name: getattr(stored, name).numpy() for name in trainer.buffer.FIELDS})
    twin = np.random.default_rng()
    twin.bit_generator.state = trainer.buffer.rng.bit_generator.state
    batch = trainer.sample_batch()
    rows = twin.integers(0, 500, size=cfg.sac.batch_size)
    chosen = twin.random(cfg.sac.batch_size) < 0.5
    plain = _batch(cfg.env_layout, 500, seed=3)
    expected = trainer.mirror.mirrored(plain).obs[rows]
    assert torch.equal(batch.obs[chosen], expected[chosen]) and torch.equal(
        batch.obs[~chosen], plain.obs[rows][~chosen]
    )
    assert 0 < chosen.sum() < len(chosen)
