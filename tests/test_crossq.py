"""CrossQ (training/crossq.py) and its batch renormalisation: each behaviour checked against an answer
worked out independently (batch statistics by hand, a bandit whose best action and value are known)."""

from __future__ import annotations

import pytest
import torch

from training.agents import make_agent
from training.batch_renorm import BatchRenorm, RenormLinear
from training.crossq import CrossQ
from training.droq import DroQ
from training.recipes import crossq_config
from training.replay import Batch
from training.sac import SAC, SACConfig


def test_batch_renorm_warms_up_as_batch_norm_then_matches_the_running_statistics_in_its_forward_pass():
    torch.manual_seed(0)
    layer = BatchRenorm(3, momentum=0.5, warmup=2)
    data = torch.randn(64, 3) * torch.tensor([1.0, 4.0, 0.5]) + torch.tensor([2.0, -1.0, 0.0])
    for _ in range(2):  # warm-up: each batch normalised by its own statistics
        out = layer(data)
        assert torch.allclose(out.mean(0), torch.zeros(3), atol=1e-5)
        assert torch.allclose(out.var(0, unbiased=False), torch.ones(3) - 1e-3 / data.var(0, unbiased=False), atol=1e-3)
    # running statistics after two updates at momentum 0.5 from (0, 1): 3/4 of the way to the data's
    assert torch.allclose(layer.running_mean, 0.75 * data.mean(0), atol=1e-5)
    assert torch.allclose(layer.running_var, 0.25 + 0.75 * data.var(0), atol=1e-4)
    for _ in range(20):
        layer(data)  # the running statistics converge to the data's
    layer.momentum = 0.0  # the pass below leaves the running statistics as they are, for the comparison
    x = data[:32].clone().requires_grad_(True)  # a batch whose statistics differ from the running ones
    train_out = layer(x)
    layer.eval()
    eval_out = layer(x.detach())
    assert torch.allclose(train_out, eval_out, atol=1e-4)  # renormalised: the running statistics' values
    train_out.sum().backward()
    # ... but the gradient still goes through the batch's mean: a constant shift of x changes nothing
    assert torch.allclose(x.grad, torch.zeros_like(x), atol=1e-4)


def test_batch_renorm_clips_its_correction_for_a_batch_far_from_the_running_statistics():
    layer = BatchRenorm(1, momentum=0.0, warmup=0)  # running statistics stay (0, 1)
    far = torch.full((16, 1), 100.0) + torch.linspace(-1, 1, 16)[:, None]
    out = layer(far)
    batch_normalised = (far - far.mean()) / torch.sqrt(far.var(unbiased=False) + 1e-3)
    r = (torch.sqrt(far.var(unbiased=False) + 1e-3) / torch.sqrt(torch.tensor(1.0 + 1e-3))).clamp(1 / 3, 3)
    assert torch.allclose(out, batch_normalised * r + 5.0, atol=1e-5)  # d clipped at 5


@pytest.mark.parametrize("warmup", [10, 0], ids=["batch-norm", "renormalised"])
def test_the_folded_layer_is_batch_renorm_then_linear_in_value_gradient_and_statistics(warmup):
    torch.manual_seed(0)
    folded = RenormLinear(6, 5, momentum=0.1, warmup=warmup)
    with torch.no_grad():
        folded.norm.weight.uniform_(0.5, 2.0)
        folded.norm.bias.uniform_(-1.0, 1.0)
        folded.norm.running_mean.uniform_(0.0, 4.0)  # (renormalised: r and d both away from 1 and 0)
    reference = torch.nn.Sequential(BatchRenorm(6, 0.1, warmup), torch.nn.Linear(6, 5))
    reference[0].load_state_dict(folded.norm.state_dict())
    reference[1].load_state_dict(folded.linear.state_dict())
    x = (torch.randn(40, 6) * 3.0 + 2.0).requires_grad_(True)
    x_ref = x.detach().clone().requires_grad_(True)
    out, out_ref = folded(x), reference(x_ref)
    assert torch.allclose(out, out_ref, atol=1e-4)
    weights = torch.randn(40, 5)
    (out * weights).sum().backward()
    (out_ref * weights).sum().backward()
    assert torch.allclose(x.grad, x_ref.grad, atol=1e-4)
    assert torch.allclose(folded.norm.weight.grad, reference[0].weight.grad, atol=1e-4)
    assert torch.allclose(folded.linear.weight.grad, reference[1].weight.grad, atol=1e-4)
    assert torch.allclose(folded.norm.running_var, reference[0].running_var, atol=1e-5)
    folded.eval()
    reference.eval()
    assert torch.allclose(folded(x.detach()), reference(x.detach()), atol=1e-4)


def _bandit_batch(n: int, generator: torch.Generator, best: torch.Tensor) -> Batch:
    """One-step episodes (done = 1) with uniform actions: Q(s, a) = -||a - best||^2 whatever s is."""
    obs = torch.randn(n, 4, generator=generator)
    action = torch.rand(n, 12, generator=generator) * 2 - 1
    reward = -(action - best).square().sum(-1)
    return Batch(obs, action, reward, obs, torch.ones(n), torch.zeros(n, 12), torch.zeros(n, 3))


def _learn_online(agent, generator: torch.Generator, best: torch.Tensor, learn, batches: int = 1000) -> None:
    """Online on the bandit: each batch is the actor's own samples, with Q(s, a) = -||a - best||^2 as reward;
    `learn(batch)` is the learner's step on it."""
    for _ in range(batches):
        obs = torch.randn(128, 4, generator=generator)
        with torch.no_grad():
            action = agent.actor.sample(obs)[0]
        reward = -(action - best).square().sum(-1)
        learn(Batch(obs, action, reward, obs, torch.ones(128), torch.zeros(128, 12), torch.zeros(128, 3)))


@pytest.mark.slow
def test_crossq_learns_a_bandit_whose_best_action_and_value_are_known():
    """Online: the actor's own samples are the data. Q(s, a) = -||a - best||^2, so the best action is
    `best` (value 0) and an action 0.15 from it in every joint is worth -12 x 0.15^2 = -0.27; the
    entropy bonus, kept small, pulls the mean a little towards the middle of the range."""
    torch.manual_seed(1)
    generator = torch.Generator().manual_seed(2)
    best = torch.linspace(-0.6, 0.6, 12)
    config = SACConfig(
        algorithm="crossq", hidden=(64, 64), lr=1e-3, adam_betas=(0.5, 0.999), policy_delay=3,
        batch_size=128, smoothing_coef=0.0, initial_alpha=0.05, alpha_min=0.01, alpha_max=0.05,
        renorm_warmup=300,
    )  # fmt: skip
    agent = CrossQ(4, -torch.ones(12), torch.ones(12), config)
    _learn_online(agent, generator, best, agent.update)
    probe = torch.randn(256, 4, generator=generator)
    with torch.no_grad():
        mean_action = agent.actor.deterministic(probe)
        agent.critic.eval()
        value_at_best = float(agent.critic(probe, best.expand(256, 12)).mean())
        aside = best + 0.15 * torch.tensor([1.0, -1.0] * 6)
        value_aside = float(agent.critic(probe, aside.expand(256, 12)).mean())
    assert float((mean_action - best).abs().max()) < 0.2
    assert abs(value_at_best) < 0.15
    assert abs(value_aside + 0.27) < 0.15


def test_crossq_normalises_observations_and_next_observations_in_one_pass_and_delays_the_actor():
    torch.manual_seed(0)
    config = SACConfig(algorithm="crossq", hidden=(32, 32), policy_delay=3, renorm_momentum=1.0)
    agent = CrossQ(4, -torch.ones(12), torch.ones(12), config)
    obs, next_obs = torch.randn(64, 4), torch.randn(64, 4) + 3.0
    batch = Batch(
        obs, torch.zeros(64, 12), torch.zeros(64), next_obs, torch.zeros(64), torch.zeros(64, 12), torch.zeros(64, 3)
    )
    actor_before = [p.detach().clone() for p in agent.actor.parameters()]
    stats = agent.update(batch)
    first = agent.critic.heads[0][0].norm
    # momentum 1: the input layer's running mean is the joint batch's, observations and next observations
    assert torch.allclose(first.running_mean[:4], torch.cat([obs, next_obs]).mean(0), atol=1e-5)
    assert "actor_loss" not in stats
    assert all(torch.equal(a, p) for a, p in zip(actor_before, agent.actor.parameters(), strict=True))
    agent.update(batch)
    stats = agent.update(batch)  # the third update moves the actor and the temperature
    assert "actor_loss" in stats and "alpha" in stats
    assert not all(torch.equal(a, p) for a, p in zip(actor_before, agent.actor.parameters(), strict=True))
    assert all(p.requires_grad for p in agent.critic.parameters())  # unfrozen after the actor step


def test_crossq_state_round_trips_with_its_running_statistics():
    torch.manual_seed(0)
    config = SACConfig(algorithm="crossq", hidden=(16, 16))
    agent = CrossQ(4, -torch.ones(12), torch.ones(12), config)
    batch = _bandit_batch(32, torch.Generator().manual_seed(0), torch.zeros(12))
    agent.update(batch)
    copy = CrossQ(4, -torch.ones(12), torch.ones(12), config)
    copy.load_state_dict(agent.state_dict())
    torch.manual_seed(5)
    a = agent.update(batch)
    torch.manual_seed(5)
    b = copy.update(batch)
    assert torch.equal(a["critic_loss"], b["critic_loss"])
    assert torch.equal(agent.critic.heads[1][2].norm.running_var, copy.critic.heads[1][2].norm.running_var)


def test_the_recipe_names_crossq_and_the_agent_factory_builds_it():
    cfg = crossq_config(task="trot", states="key")
    assert (cfg.recipe, cfg.sac.algorithm, cfg.sac.policy_delay, cfg.epoch_overlap) == ("crossq", "crossq", 3, True)
    assert cfg.reward == "paper" and cfg.action_mapping == "full_range_clip"  # the paper's problem
    assert isinstance(make_agent(10, -torch.ones(12), torch.ones(12), cfg.sac), CrossQ)
    assert isinstance(make_agent(10, -torch.ones(12), torch.ones(12), SACConfig()), SAC)
    with pytest.raises(ValueError, match="CrossQ and DroQ settings"):
        SACConfig(policy_delay=3)
    with pytest.raises(ValueError, match="demonstrations"):
        CrossQ(4, -torch.ones(12), torch.ones(12), cfg.sac).update(
            _bandit_batch(8, torch.Generator(), torch.zeros(12)),
            demo=_bandit_batch(8, torch.Generator(), torch.zeros(12)),
        )


@pytest.mark.slow
def test_droq_learns_the_same_bandit():
    """The bandit of the CrossQ test, learned by DroQ with two critic updates per batch of samples."""
    torch.manual_seed(1)
    generator = torch.Generator().manual_seed(2)
    best = torch.linspace(-0.6, 0.6, 12)
    config = SACConfig(
        algorithm="droq", hidden=(64, 64), lr=1e-3, policy_delay=2, batch_size=128, smoothing_coef=0.0,
        initial_alpha=0.05, alpha_min=0.01, alpha_max=0.05, tau=0.05, dropout=0.01,
    )  # fmt: skip
    agent = make_agent(4, -torch.ones(12), torch.ones(12), config)
    assert isinstance(agent, DroQ)

    def twice(batch: Batch) -> None:
        for _ in range(2):
            agent.update(batch)

    _learn_online(agent, generator, best, twice)
    probe = torch.randn(256, 4, generator=generator)
    with torch.no_grad():
        mean_action = agent.actor.deterministic(probe)
        agent.critic.eval()
        value_at_best = float(agent.critic(probe, best.expand(256, 12)).mean())
    assert float((mean_action.mean(0) - best).abs().max()) < 0.1  # the best action, on average over states
    assert float((mean_action - best).abs().max()) < 0.3  # and in every probed state
    assert abs(value_at_best) < 0.15


def test_droq_keeps_target_critics_that_trail_by_tau_and_the_recipe_sets_its_ratio():
    from training.recipes import droq_config

    torch.manual_seed(0)
    config = SACConfig(algorithm="droq", hidden=(16, 16), tau=0.5, policy_delay=20)
    agent = DroQ(4, -torch.ones(12), torch.ones(12), config)
    before = [p.detach().clone() for p in agent.critic_target.parameters()]
    agent.update(_bandit_batch(32, torch.Generator().manual_seed(0), torch.zeros(12)))
    for old, target, live in zip(before, agent.critic_target.parameters(), agent.critic.parameters(), strict=True):
        assert torch.allclose(target, old + 0.5 * (live - old), atol=1e-6)  # Polyak at tau 0.5
    assert "critic_target" in agent.state_dict()
    cfg = droq_config(task="trot", states="key")
    assert (cfg.updates_per_step, cfg.sac.policy_delay, cfg.sac.algorithm) == (20.0, 20, "droq")
    assert droq_config(task="trot", states="key", updates_per_step=5).sac.policy_delay == 5


@pytest.mark.slow
@pytest.mark.parametrize("update_path", ["manual", "autograd"])
def test_the_paper_recipes_sac_learns_the_same_bandit(update_path):
    """The bandit of the CrossQ test, learned by SAC with the paper recipe's learner (AdamW with weight decay,
    the authors' initialisation, temperature bounds, twin target critics) on both update paths: the hand-written
    one the recipe runs and the autograd definition. Faster settings than the recipe's (lr, width) so it learns
    in 1000 batches, the temperature held in [0.01, 0.05] as in the other learners' bandit tests, and three
    critic-only updates before each full one: with one actor step per critic step (the recipe's), the actor
    chases critics that have not yet learned the action's effect, and after 4000 batches the critics still rate
    every action alike (CrossQ's test delays its actor 3 steps, DroQ's takes 2 critic steps per batch, for the
    same reason)."""
    from dataclasses import replace

    from training.recipes import paper_config

    torch.manual_seed(1)
    generator = torch.Generator().manual_seed(2)
    best = torch.linspace(-0.6, 0.6, 12)
    recipe = paper_config(task="trot", states="key").sac
    assert (recipe.optimizer, recipe.init, recipe.update_path) == ("adamw", "paper", "manual")
    config = replace(
        recipe, hidden=(64, 64), lr=1e-3, smoothing_coef=0.0, initial_alpha=0.05, alpha_min=0.01, alpha_max=0.05,
        update_path=update_path,
    )  # fmt: skip
    agent = make_agent(4, -torch.ones(12), torch.ones(12), config)
    assert type(agent) is SAC

    def critics_first(batch: Batch) -> None:
        for _ in range(3):
            agent.update(batch, actor=False)
        agent.update(batch)

    _learn_online(agent, generator, best, critics_first)
    probe = torch.randn(256, 4, generator=generator)
    with torch.no_grad():
        # the known answer is for the policy SAC learns, a stochastic one: its samples' mean is `best`
        samples = torch.stack([agent.actor.sample(probe)[0] for _ in range(64)]).mean(0)
        value_at_best = float(agent.critic(probe, best.expand(256, 12)).min(0).values.mean())
        aside = best + 0.15 * torch.tensor([1.0, -1.0] * 6)
        value_aside = float(agent.critic(probe, aside.expand(256, 12)).min(0).values.mean())
    assert float((samples.mean(0) - best).abs().max()) < 0.1  # the best action, on average over states
    assert float((samples - best).abs().max()) < 0.3  # and in every probed state
    assert abs(value_at_best) < 0.15
    assert abs(value_aside + 0.27) < 0.15
