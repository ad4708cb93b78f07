"""Training pieces that decide what is learned: reward relabelling and the velocity curriculum."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from a1_core import convention as cv
from a1_core.layouts import Layout
from a1_core.tasks import get_task

from training.config import RunConfig
from training.env import A1LocomotionEnv
from training.replay import ReplayBuffer
from training.rewards import heading_velocity, relabel_velocity
from training.train import Trainer

ROOT = Path(__file__).resolve().parents[1]


def test_relabelled_reward_equals_the_reward_of_the_other_speed():
    """Same seed, same actions: rewards of the 0.5 m/s task relabelled for 0.2 m/s equal a 0.2 m/s task's."""
    trot = get_task("trot")
    slow = dataclasses.replace(trot, desired_velocity=0.2)
    layout = Layout.named("trot")
    envs = [A1LocomotionEnv(task, layout, init_mode="key", seed=3) for task in (trot, slow)]
    for env in envs:
        env.reset(seed=3)
    rng = np.random.default_rng(0)
    relabelled, wanted, speeds, stored = [], [], [], []
    for _ in range(15):
        action = rng.uniform(-0.3, 0.3, 12)
        (_, reward, *_, info), (_, reward_slow, *_) = (env.step(action) for env in envs)
        velocity = heading_velocity(info["truth"])
        speeds.append(velocity[0])
        stored.append(reward)
        relabelled.append(relabel_velocity(trot, np.array(reward), velocity, 0.2))
        wanted.append(reward_slow)
    for env in envs:
        env.close()
    assert np.ptp(speeds) > 0.01  # the robot moved, so the velocity term changed along the way
    np.testing.assert_allclose(relabelled, wanted, atol=1e-12)
    assert np.abs(np.subtract(relabelled, stored)).max() > 1e-3  # and the speed mattered


def make_trainer(tmp_path, **changes) -> Trainer:
    changes.setdefault("velocity_curriculum_start", 0.1)
    cfg = RunConfig(task="trot", states="key", replay_capacity=64, **changes)
    return Trainer(cfg, tmp_path / "run", "test")


def test_curriculum_raises_the_speed_only_when_twenty_episodes_reach_it(tmp_path):
    trainer = make_trainer(tmp_path)
    assert trainer.target_velocity == pytest.approx(0.1)
    trainer.recent.extend([(1.0, 250, 0.09)] * 20)
    trainer.advance_curriculum(19)
    assert trainer.target_velocity == pytest.approx(0.1)  # 19 episodes at this speed: too few
    trainer.advance_curriculum(1)
    assert trainer.target_velocity == pytest.approx(0.15)
    trainer.advance_curriculum(20)  # the same 20 episodes, 0.09 < 0.8 * 0.15
    assert trainer.target_velocity == pytest.approx(0.15)
    for _ in range(20):
        trainer.recent.append((1.0, 250, 0.6))
        trainer.advance_curriculum(1)
    assert trainer.target_velocity == pytest.approx(0.2)
    trainer.target_velocity = 0.48
    trainer.advance_curriculum(20)
    assert trainer.target_velocity == pytest.approx(0.5)  # capped at the task's own desired speed


def test_curriculum_speed_survives_a_light_checkpoint(tmp_path):
    trainer = make_trainer(tmp_path)
    trainer.target_velocity, trainer.episodes_at_target = 0.35, 7
    path = tmp_path / "state_light.pt"
    torch.save(trainer.light_state(), path)
    resumed = make_trainer(tmp_path)
    resumed.load_light(path)
    assert (resumed.target_velocity, resumed.episodes_at_target) == (pytest.approx(0.35), 7)


def test_sampled_batches_carry_the_curriculum_reward(tmp_path):
    trainer = make_trainer(tmp_path)
    task = trainer.task
    n = 64
    rng = np.random.default_rng(1)
    velocity = rng.uniform(-0.2, 0.6, (n, 3)).astype(np.float32)
    reward = rng.uniform(0, 1, n).astype(np.float32)
    size = trainer.layout.size
    trainer.buffer.add_many(
        obs=np.zeros((n, size)),
        action=np.zeros((n, 12)),
        reward=reward,
        next_obs=np.zeros((n, size)),
        done=np.zeros(n),
        joint_position=np.zeros((n, 12)),
        velocity=velocity,
    )
    trainer.buffer.rng = np.random.default_rng(5)
    batch = trainer.sample_batch()
    index = np.random.default_rng(5).integers(0, n, trainer.cfg.sac.batch_size)
    expected = relabel_velocity(task, reward[index], velocity[index], 0.1)
    np.testing.assert_allclose(batch.reward.numpy(), expected, rtol=1e-6)
    trainer.target_velocity = task.desired_velocity  # curriculum done: rewards as stored
    trainer.buffer.rng = np.random.default_rng(5)
    np.testing.assert_array_equal(trainer.sample_batch().reward.numpy(), reward[index])


def test_buffers_saved_without_velocities_are_flagged():
    buffer = ReplayBuffer(8, 4)
    old = {name: np.zeros((2, *getattr(buffer, name).shape[1:]), np.float32) for name in ReplayBuffer.FIELDS}
    del old["velocity"]
    old["meta"] = np.array([2, 2])
    buffer.load_state(old)
    assert not buffer.has_velocity


def test_scripted_gait_follows_the_reference_schedule_and_walks_forward():
    from a1_core.tasks import reference_contact

    from training.demos import ScriptedGait, collect_demonstrations

    trot = get_task("trot")
    gait = ScriptedGait(trot, steps_per_cycle=12, lead=0)
    swing, progress = gait._schedule
    for step in range(12):
        np.testing.assert_array_equal(swing[step], ~reference_contact("trot", step / 12))
    assert np.all((progress > 0) & (progress < 1))
    bounds = trot.action_bounds
    for step in range(12):
        q = gait.joint_targets(step)
        assert np.all(q >= bounds.lo - 1e-12) and np.all(q <= bounds.hi + 1e-12)
    env = A1LocomotionEnv(trot, Layout.named("trot"), init_mode="key", seed=0)
    env.reset(seed=0, options={"pose": trot.evaluation_case(0)[1]})
    data, episodes = collect_demonstrations(env, ScriptedGait(trot, 12, lift=0.5), 125, noise=0.0, seed=0)
    env.close()
    assert len(data["reward"]) == 125 and data["velocity"].shape == (125, 3)
    assert data["velocity"][25:, 0].mean() > 0.25  # an open-loop trot, yet it walks forward


def test_scripted_gait_pitch_feedback_moves_every_hip_pitch_by_the_gain():
    from training.demos import ScriptedGait, demonstration_script

    pace = get_task("pace")
    open_loop = ScriptedGait(pace, 12, stride=0.2, lift=0.5)
    closed = demonstration_script(pace, 12, stride=0.2, lift=0.5, pitch_gain=-1.0)
    states = {"gravity_vector": np.array([0.3, 0.0, -0.95])}
    delta = (closed.joint_targets(4, states) - open_loop.joint_targets(4)).reshape(4, 3)
    np.testing.assert_allclose(delta, np.tile([0.0, -0.3, 0.0], (4, 1)), atol=1e-12)
    with pytest.raises(ValueError, match="closed-loop"):
        closed.joint_targets(4)


def test_scripted_recovery_mirrors_its_sides_and_stands_up_from_the_back():
    from a1_core.tasks import RECOVERY_KEY_POSE
    from a1_saliency.metrics import STAND_HEIGHT

    from training.demos import ScriptedRecovery, demonstration_script

    recovery = get_task("recovery")
    script = demonstration_script(recovery, 12, stride=0.3, lift=0.35)
    assert isinstance(script, ScriptedRecovery)
    with pytest.raises(ValueError, match="closed-loop"):
        script.joint_targets(0)
    upright = script.joint_targets(0, {"gravity_vector": np.array([0.0, 0.0, -1.0])})
    np.testing.assert_array_equal(upright, cv.NOMINAL_POSE)
    left = script.joint_targets(0, {"gravity_vector": np.array([0.0, 0.9, -0.1])}).reshape(4, 3)
    right = script.joint_targets(0, {"gravity_vector": np.array([0.0, -0.9, -0.1])}).reshape(4, 3)
    # lying on the left side is the mirror image of lying on the right: legs swap, hip rolls flip sign
    mirror = right[[1, 0, 3, 2]] * np.array([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(left, mirror)
    env = A1LocomotionEnv(recovery, Layout.named("recovery"), seed=0)
    env.reset(options={"pose": recovery.key_poses[RECOVERY_KEY_POSE["back"]]})
    heights = []
    # 5 s: on the URDF's inertia and self-collision the script (searched on the old physics, where it stood
    # in 1.2 s) needs 4.3 s and bounces once; re-searching it is listed as open in training/README.md
    for step in range(125):
        env.step(env.bounds.to_action(script.joint_targets(step, env.estimator.states)))
        heights.append(env.sim.ground_truth().base_position[2])
    env.close()
    assert max(heights) >= STAND_HEIGHT and env.estimator.states["gravity_vector"][2] < -0.95


def test_critic_only_updates_leave_the_actor_alone(tmp_path):
    trainer = make_trainer(tmp_path)
    n, size = 64, trainer.layout.size
    rng = np.random.default_rng(2)
    trainer.buffer.add_many(
        obs=rng.normal(size=(n, size)),
        action=rng.uniform(-1, 1, (n, 12)),
        reward=rng.uniform(0, 1, n),
        next_obs=rng.normal(size=(n, size)),
        done=np.zeros(n),
        joint_position=np.zeros((n, 12)),
        velocity=np.zeros((n, 3)),
    )
    actor = [p.detach().clone() for p in trainer.sac.actor.parameters()]
    critic = [p.detach().clone() for p in trainer.sac.critic.parameters()]
    trainer.sac.update(trainer.sample_batch(), actor=False)
    assert all(torch.equal(a, b) for a, b in zip(actor, trainer.sac.actor.parameters(), strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(critic, trainer.sac.critic.parameters(), strict=True))


def test_behaviour_cloning_fits_the_scripted_actions():
    from a1_core.network import GaussianActor

    from training.demos import behaviour_clone

    torch.manual_seed(0)
    rng = np.random.default_rng(3)
    obs = rng.normal(size=(512, 8)).astype(np.float32)
    actions = np.tanh(obs[:, :1] * np.linspace(-1, 1, 12)).astype(np.float32)  # a smooth function of obs
    actor = GaussianActor(8, (64, 64))
    with torch.no_grad():
        before = float(((torch.tanh(actor(torch.as_tensor(obs))[0]) - torch.as_tensor(actions)) ** 2).mean())
    after = behaviour_clone(actor, obs, actions, updates=400)
    assert after < 0.1 * before
    with torch.no_grad():
        log_std = actor(torch.as_tensor(obs))[1]
    assert abs(float(log_std.mean()) - np.log(0.1)) < 0.5


def _fill(buffer: ReplayBuffer, n: int, seed: int, reward: float = 0.5) -> None:
    rng = np.random.default_rng(seed)
    size = buffer.obs.shape[1]
    buffer.add_many(
        obs=rng.normal(size=(n, size)),
        action=rng.uniform(-1, 1, (n, 12)),
        reward=np.full(n, reward),
        next_obs=rng.normal(size=(n, size)),
        done=np.zeros(n),
        joint_position=np.zeros((n, 12)),
        velocity=np.zeros((n, 3)),
    )


def test_batches_mix_in_the_demonstrations_at_the_configured_share(tmp_path):
    trainer = make_trainer(tmp_path, demo_steps=40, demo_fraction=0.25, velocity_curriculum_start=0.0)
    _fill(trainer.buffer, 64, seed=1, reward=0.0)
    _fill(trainer.demo_buffer, 40, seed=2, reward=1.0)
    seen = {}

    def spy(batch, actor=True, demo=None):
        seen["policy"], seen["demo"] = batch.reward.numpy(), demo.reward.numpy()
        return {}

    trainer.sac.update = spy
    trainer.update()
    assert len(seen["policy"]) == 96 and len(seen["demo"]) == 32  # 25% of 128
    assert np.all(seen["policy"] == 0.0) and np.all(seen["demo"] == 1.0)  # each from its own buffer


def test_demonstrations_survive_a_checkpoint(tmp_path):
    trainer = make_trainer(tmp_path, demo_steps=40, demo_fraction=0.25)
    trainer.run_dir.mkdir(parents=True)
    _fill(trainer.buffer, 64, seed=1)
    _fill(trainer.demo_buffer, 40, seed=2)
    trainer.save()
    resumed = make_trainer(tmp_path, demo_steps=40, demo_fraction=0.25)
    resumed.load()
    assert resumed.demo_buffer.size == 40
    np.testing.assert_array_equal(resumed.demo_buffer.obs, trainer.demo_buffer.obs)
    assert (trainer.run_dir / "snapshots" / f"{trainer.env_steps:08d}" / "policy.json").exists()


def test_behaviour_cloning_is_kept_only_where_the_critics_prefer_the_demonstration(tmp_path):
    from training.replay import Batch

    trainer = make_trainer(tmp_path, demo_steps=40, demo_fraction=0.25)
    trainer.sac.config.bc_weight = 1.0
    _fill(trainer.demo_buffer, 40, seed=3)
    demo = trainer.demo_buffer.sample(32)
    sac = trainer.sac
    own = torch.tanh(sac.actor(demo.obs)[0]).detach()
    loss, kept = sac._behaviour_cloning(demo, own, 32)
    with torch.no_grad():
        prefer = sac.critic(demo.obs, demo.action).min(0).values > sac.critic(demo.obs, own).min(0).values
    in_rad = (own - demo.action) * 0.5 * (sac.action_span)  # joint-target units, as the smoothing loss
    expected = (prefer.float() * (in_rad**2).sum(-1)).mean()
    assert float(kept) == pytest.approx(float(prefer.float().mean()))
    assert float(loss) == pytest.approx(float(expected), rel=1e-5)
    assert 0.0 < float(kept) < 1.0  # an untrained critic prefers some demonstrations, not all
    both = Batch.concat(trainer.demo_buffer.sample(8), demo)
    assert len(both.reward) == 40 and torch.equal(both.obs[8:], demo.obs)


def test_cloning_term_pulls_the_actor_to_the_demonstrated_actions(tmp_path):
    trainer = make_trainer(tmp_path, demo_steps=64, demo_fraction=0.5)
    trainer.sac.config.bc_weight = 10.0
    trainer.sac.config.smoothing_coef = 0.0
    _fill(trainer.buffer, 64, seed=4)
    _fill(trainer.demo_buffer, 64, seed=5)
    trainer.sac.config.q_filter = False  # every demonstration sample is cloned
    demo = trainer.demo_buffer

    def distance() -> float:
        with torch.no_grad():
            own = torch.tanh(trainer.sac.actor(torch.as_tensor(demo.obs))[0])
        return float(((own - torch.as_tensor(demo.action)) ** 2).sum(-1).mean())

    before = distance()
    for _ in range(300):
        trainer.update()
    assert distance() < 0.5 * before


def test_select_ranks_a_runs_policies_by_evaluation(tmp_path):
    import json

    from training.select import candidates, select

    trainer = make_trainer(tmp_path, velocity_curriculum_start=0.0)
    run = trainer.run_dir
    trainer.export_policy(run / "snapshots" / "00000250")
    trainer.env_steps = 500
    trainer.export_policy(run / "snapshots" / "00000500")
    trainer.export_policy(run / "best")
    assert [p.name for p in candidates(run)] == ["00000250", "00000500", "best"]
    summary = select(run, episodes=1, duration=2.0)
    rows = summary["candidates"]
    assert [r["env_steps"] for r in rows] == [0, 500, 500]
    best = max(rows, key=lambda r: (r["successes"], r["overall"]))
    assert summary["selected"] == best
    assert json.loads((run / "selection.json").read_text())["selected"] == best
    assert summary["duration_s"] == 2.0 and rows[0]["episodes"] == 1
    assert (run / "selected" / "policy.safetensors").exists()


def test_without_the_q_filter_every_demonstration_is_cloned(tmp_path):
    trainer = make_trainer(tmp_path, demo_steps=40, demo_fraction=0.25)
    trainer.sac.config.q_filter = False
    _fill(trainer.demo_buffer, 40, seed=6)
    demo = trainer.demo_buffer.sample(32)
    own = torch.tanh(trainer.sac.actor(demo.obs)[0]).detach()
    loss, kept = trainer.sac._behaviour_cloning(demo, own, 32)
    assert float(kept) == 1.0
    in_rad = (own - demo.action) * 0.5 * trainer.sac.action_span
    assert float(loss) == pytest.approx(float((in_rad**2).sum(-1).mean()), rel=1e-5)


def test_velocity_in_the_initial_heading_sees_a_turn():
    from types import SimpleNamespace

    from a1_core.rotations import yaw_matrix

    yaw = 0.5
    quat = np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])
    truth = SimpleNamespace(base_orientation=quat, base_linear_velocity=yaw_matrix(yaw) @ np.array([0.4, 0.0, 0.0]))
    np.testing.assert_allclose(heading_velocity(truth), [0.4, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(heading_velocity(truth, 0.0), [0.4 * np.cos(yaw), 0.4 * np.sin(yaw), 0.0], atol=1e-12)


def test_initial_frame_env_rewards_the_velocity_it_reports():
    from training.rewards import velocity_term

    trot = get_task("trot")
    env = A1LocomotionEnv(trot, Layout.named("trot"), init_mode="key", seed=0, velocity_frame="initial")
    env.reset(seed=0, options={"pose": trot.evaluation_case(0)[1]})
    reference = env._reference_yaw
    rng = np.random.default_rng(0)
    for _ in range(30):
        _, _, terminated, _, info = env.step(rng.uniform(-0.3, 0.3, 12))
        expected = heading_velocity(info["truth"], reference)
        np.testing.assert_array_equal(info["velocity"], expected)
        assert info["terms"]["base_linear_velocity"] == pytest.approx(float(velocity_term(trot, expected)))
        if terminated:
            break
    env.close()
    with pytest.raises(ValueError, match="velocity_frame"):
        A1LocomotionEnv(trot, Layout.named("trot"), velocity_frame="world")


def test_the_paper_reward_in_the_initial_heading_charges_the_turn():
    """`--velocity-frame initial` with the paper recipe: the gait velocity terms read the velocity in the episode's
    first heading, which a turn moves away from (in the current heading they would not see it)."""
    from test_paper_recipe import _recipe_config_from

    from training.rewards import PAPER_SCALE, phi

    trot = get_task("trot")
    env = A1LocomotionEnv(trot, Layout.named("trot"), seed=0, velocity_frame="initial", reward="paper")
    env.reset(seed=0, options={"pose": trot.evaluation_case(0)[1]})
    rng = np.random.default_rng(0)
    differs = 0.0
    for _ in range(30):
        _, _, terminated, _, info = env.step(rng.uniform(-0.5, 0.5, 12))
        initial = heading_velocity(info["truth"], env._reference_yaw)
        scale = PAPER_SCALE["velocity_gait"]
        assert info["terms"]["velocity_x"] == pytest.approx(phi(trot.desired_velocity - initial[0], scale), rel=1e-12)
        assert info["terms"]["velocity_y"] == pytest.approx(phi(float(initial[1]), scale), rel=1e-12)
        differs = max(differs, abs(info["terms"]["velocity_y"] - phi(float(heading_velocity(info["truth"])[1]), scale)))
        if terminated:
            break
    env.close()
    assert differs > 1e-3  # the robot turned enough for the two frames to disagree
    cfg = _recipe_config_from(["--recipe", "paper", "--task", "trot", "--velocity-frame", "initial"])
    assert (cfg.recipe, cfg.velocity_frame) == ("paper", "initial")
    from experiments.comparison import training_of

    meta = {"produced_by": {"run_config": cfg.to_dict(), "algorithm": "sac"}}
    assert training_of(meta, "trot") == ("SAC from scratch (paper recipe, velocity in the initial heading)",) * 2
    with pytest.raises(SystemExit, match="task .recovery. has none .*drop --velocity-frame"):
        _recipe_config_from(["--recipe", "paper", "--task", "recovery", "--velocity-frame", "initial"])


def test_random_drops_score_the_shipped_recovery_policy_and_refuse_gaits():
    from a1_core.controller import PolicyController

    from training.evaluate import random_drops

    controller = PolicyController.load("policies/seeded/recovery_key")
    committed = json.loads(Path("policies/seeded/recovery_key/eval.json").read_text())["random_drops"]
    result = random_drops(controller, 2, seed=committed["seed"])
    assert result["episodes"] == 2 and len(result["stand_times"]) == 2
    # the first two of the drops its eval.json reports, again: the shipped policy stands for good from both; from
    # the first only after 3.2 s (it is upright from 2.8 s but tilts past 15 deg once more), so one of them counts
    assert result["stand_times"] == pytest.approx(committed["stand_times"][:2]) == [3.2, 2.12]
    assert result["successes"] == 1
    with pytest.raises(ValueError, match="gait"):
        random_drops(PolicyController.load("policies/seeded/trot_key"), 1)


def test_random_drops_never_start_with_a_leg_inside_the_body():
    from a1_core.tasks import get_task
    from a1_sim.config import SimConfig
    from a1_sim.simulator import A1Simulator

    from training.evaluate import drop_poses

    poses = drop_poses(20, seed=1000)
    rng = np.random.default_rng(1000)
    unfiltered = [get_task("recovery").random_pose(rng) for _ in range(20)]
    sim = A1Simulator(SimConfig(seed=0))
    try:
        assert not any(sim.pose_self_contacts(p) for p in poses)
        assert any(sim.pose_self_contacts(p) for p in unfiltered)  # the raw draws do hold such starts
    finally:
        sim.close()


def _fill_random(trainer: Trainer, n: int = 64) -> None:
    rng = np.random.default_rng(2)
    size = trainer.layout.size
    trainer.buffer.add_many(
        obs=rng.normal(size=(n, size)),
        action=rng.uniform(-1, 1, (n, 12)),
        reward=rng.uniform(0, 1, n).astype(np.float32),
        next_obs=rng.normal(size=(n, size)),
        done=np.zeros(n),
        joint_position=rng.normal(size=(n, 12)),
        velocity=rng.normal(size=(n, 3)).astype(np.float32),
    )


def _actor_and_critic(trainer: Trainer) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
    return [p.clone() for p in trainer.sac.actor.parameters()], [p.clone() for p in trainer.sac.critic.parameters()]


@pytest.mark.parametrize("hold", [0, 500])
def test_a_light_continuation_trains_the_critics_alone_until_the_buffer_is_refilled(tmp_path, hold):
    """Continuing without the replay buffer, the actor waits `light_resume_critic_steps` while the critics learn
    from the refilled data (updating both at once on a narrow buffer collapsed a trot, docs/light_resume/)."""
    trainer = make_trainer(tmp_path, velocity_curriculum_start=0.0, light_resume_critic_steps=hold)
    trainer.env_steps = 1000
    path = tmp_path / "state_light.pt"
    torch.save(trainer.light_state(), path)
    resumed = make_trainer(tmp_path, velocity_curriculum_start=0.0, light_resume_critic_steps=hold)
    resumed.load_light(path)
    _fill_random(resumed)
    actor, critic = _actor_and_critic(resumed)
    resumed.update()
    moved_actor, moved_critic = _actor_and_critic(resumed)
    assert any(not torch.equal(a, b) for a, b in zip(critic, moved_critic, strict=True))
    assert all(torch.equal(a, b) for a, b in zip(actor, moved_actor, strict=True)) == (hold > 0)
    resumed.env_steps += hold  # refilled: the actor learns again
    resumed.update()
    assert any(not torch.equal(a, b) for a, b in zip(moved_actor, resumed.sac.actor.parameters(), strict=True))
    # the hold is a counter of the run, so a continuation stopped during it resumes with it
    torch.save(resumed.light_state(), path)
    assert int(torch.load(path, weights_only=True)["counters"][5]) == 1000 + hold


def test_a_checkpoint_holds_exactly_the_keys_its_schema_documents(tmp_path):
    from training.run_state import FULL_KEYS, LIGHT_KEYS, Counters

    trainer = make_trainer(tmp_path)
    assert set(trainer.light_state()) == LIGHT_KEYS
    trainer.run_dir.mkdir(parents=True, exist_ok=True)
    trainer.save()
    full = torch.load(trainer.run_dir / "state.pt", weights_only=True)
    assert set(full) == FULL_KEYS - {"demo_buffer", "demo_buffer_rng"}  # (no demonstrations in this run)
    # counters saved before the later fields existed load with zeros in them
    old = Counters.from_tensor(torch.tensor([5000, 20, 1, 1, 0], dtype=torch.int64))
    assert old == Counters(5000, 20, 1, 1, 0, 0)
    assert Counters.from_tensor(Counters(1, 2, 3, 4, 5, 6).to_tensor()) == Counters(1, 2, 3, 4, 5, 6)


def test_the_training_env_filters_every_sensor_sample_as_the_rollout_does():
    """The env the policies learn in makes its observations as the rollout (and so the graph) does: the
    estimator takes every 500 Hz sample of a control period, not only the one at the control instant."""
    from a1_core.controller import PolicyController
    from a1_core.poses import InitialPose
    from a1_sim.config import SimConfig
    from a1_sim.rollout import rollout

    controller = PolicyController.load(ROOT / "policies/scratch/trot_full_sigma05")
    estimator = controller.metadata.estimator
    assert estimator.filter_rate_hz == 500.0 and estimator.samples_per_control == 20
    env = A1LocomotionEnv("trot", controller.layout, SimConfig(), estimator, episode_seconds=1.0)
    obs, _ = env.reset(options={"pose": InitialPose()})
    observations, targets = [obs], []
    rng = np.random.default_rng(0)
    for _ in range(10):
        obs, *_, info = env.step(rng.uniform(-1.0, 1.0, 12))
        observations.append(obs)
        targets.append(info["joint_targets"])
    record = rollout(controller, SimConfig(), InitialPose(), duration=0.4, open_loop_targets=np.array(targets))
    np.testing.assert_array_equal(np.array(record.observations), np.array(observations[:10]))


@pytest.mark.slow
def test_select_by_heading_held_prefers_the_trot_that_keeps_its_heading(tmp_path):
    """Two trots that both meet the criterion on the validation starts: the arc-walker scores the higher overall
    metric, so the criterion's ranking picks it; ranked by heading held, the straight one wins."""
    import shutil

    from training.select import select

    root = Path(__file__).resolve().parents[1]
    for steps, source in ((100, "scratch/trot_key_initial_full_critics_sigma05_s1"), (200, "seeded/trot_key")):
        folder = tmp_path / "snapshots" / f"{steps:08d}"
        shutil.copytree(
            root / "policies" / source, folder, ignore=shutil.ignore_patterns("*.md", "*.png", "*.pt", "*.csv")
        )
        meta = json.loads((folder / "policy.json").read_text())
        meta["produced_by"] = {"env_steps": steps}
        (folder / "policy.json").write_text(json.dumps(meta))
    by_criterion = select(tmp_path, episodes=2)
    rows = {r["policy"]: r for r in by_criterion["candidates"]}
    assert rows["00000100"]["successes"] == rows["00000200"]["successes"] == 2
    assert rows["00000100"]["successes_heading_held"] < rows["00000200"]["successes_heading_held"]
    assert by_criterion["selected"]["policy"] == "00000100" and by_criterion["ranked_by"] == "criterion"
    by_heading = select(tmp_path, episodes=2, rank_by="heading_held")
    assert by_heading["selected"]["policy"] == "00000200" and by_heading["ranked_by"] == "heading_held"
    assert json.loads((tmp_path / "selection.json").read_text())["ranked_by"] == "heading_held"


def test_select_refuses_a_ranking_the_task_does_not_have_before_evaluating(tmp_path, monkeypatch):
    import shutil

    from training import select as module

    root = Path(__file__).resolve().parents[1]
    shutil.copytree(
        root / "policies/scratch/recovery_full",
        tmp_path / "best",
        ignore=shutil.ignore_patterns("*.md", "*.png", "*.pt", "*.csv"),
    )
    monkeypatch.setattr(module, "evaluate", lambda *a, **k: pytest.fail("evaluated before refusing"))
    with pytest.raises(SystemExit, match="not a reading of a recovery's evaluation"):
        module.select(tmp_path, rank_by="heading_held")
    assert json.loads((tmp_path / "best" / "policy.json").read_text())["task"] == "recovery"
