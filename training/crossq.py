"""CrossQ (Bhatt et al., ICLR 2024): soft actor-critic without target networks, whose critics use batch
renormalisation; one update per environment step reaches the sample efficiency that SAC needs many
updates per step (or target networks and patience) for.

The critics see (obs, action) and (next_obs, next_action) in one forward pass, so both share one set of
batch statistics (the bootstrap targets are then read from the same network, with the gradient stopped);
the actor and temperature are updated every `policy_delay` critic updates, against the critics in
evaluation mode. The actor is this project's GaussianActor without normalisation, so a CrossQ policy
exports to the same checkpoint format, and the smoothing loss is the one SAC pays (training/sac.py).
Written once, with autograd.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from typing import Any

import torch
from a1_core.network import GaussianActor

from training.batch_renorm import BatchRenormCritic
from training.replay import Batch
from training.sac import SACConfig, clip_temperature, learner_state, load_learner_state, paper_actor_initialisation


class CrossQ:
    name = "CrossQ"

    def __init__(self, obs_dim: int, action_lo: torch.Tensor, action_hi: torch.Tensor, config: SACConfig) -> None:
        self.config = config
        self.actor = GaussianActor(obs_dim, config.hidden, log_std_min=config.log_std_min)
        if config.init == "paper":
            paper_actor_initialisation(self.actor)
        self.critic = self._make_critic(obs_dim, self.actor.action_dim, config.critic_hidden or config.hidden)
        self.log_alpha = torch.tensor(math.log(config.initial_alpha), requires_grad=True)
        optimiser = torch.optim.AdamW if config.optimizer == "adamw" else torch.optim.Adam
        opt: dict[str, Any] = {
            "lr": config.lr,
            "weight_decay": config.weight_decay,
            "betas": config.adam_betas,
            "fused": True,
        }
        self.actor_opt = optimiser(self.actor.parameters(), **opt)
        self.critic_opt = optimiser(self.critic.parameters(), **opt)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=config.lr, betas=config.adam_betas, fused=True)
        self.action_lo = action_lo.float()
        self.action_span = (action_hi - action_lo).float()
        self.updates = 0

    def _make_critic(self, obs_dim: int, action_dim: int, widths: tuple[int, ...]) -> torch.nn.Module:
        cfg = self.config
        return BatchRenormCritic(obs_dim, action_dim, widths, momentum=cfg.renorm_momentum, warmup=cfg.renorm_warmup)

    def _critic_loss(self, batch: Batch, alpha: torch.Tensor) -> torch.Tensor:
        """Observations and next observations through the critics in one pass (one set of batch statistics);
        the bootstrap target from the same pass, its gradient stopped."""
        n = len(batch.reward)
        with torch.no_grad():
            next_action, next_log_prob, _ = self.actor.sample(batch.next_obs)
        self.critic.train()
        q_both = self.critic(torch.cat([batch.obs, batch.next_obs]), torch.cat([batch.action, next_action]))
        q, q_next = q_both[:, :n], q_both[:, n:].detach()
        soft_next = q_next.min(0).values - alpha * next_log_prob
        target = batch.reward + self.config.discount * (1.0 - batch.done) * soft_next
        return (q - target).square().mean(1).sum()

    def _after_critic_step(self) -> None:
        """CrossQ keeps no target networks."""

    def _critic_for_actor(self) -> None:
        """The actor reads the critics with the running statistics (evaluation mode)."""
        self.critic.eval()

    def update(self, batch: Batch, actor: bool = True, demo: Batch | None = None) -> dict[str, torch.Tensor]:
        """One critic step, and every `policy_delay`-th update an actor and temperature step (never with
        `actor=False`). Returns detached losses; the actor's only on updates that made an actor step."""
        if demo is not None:
            raise ValueError(f"{self.name} learns from scratch: demonstrations are for the project's seeded SAC")
        cfg = self.config
        alpha = self.log_alpha.exp().detach()
        critic_loss = self._critic_loss(batch, alpha)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        self._after_critic_step()
        self.updates += 1
        stats = {"critic_loss": critic_loss.detach()}
        if not actor or self.updates % cfg.policy_delay != 0:
            return stats

        self._critic_for_actor()
        action, log_prob, mean_action = self.actor.sample(batch.obs)
        with frozen(self.critic):
            q_pi = self.critic(batch.obs, action).min(0).values
        targets = self.action_lo + (mean_action + 1.0) * 0.5 * self.action_span
        smoothing = (targets - batch.joint_position).square().sum(-1).mean()
        actor_loss = (alpha * log_prob - q_pi).mean() + cfg.smoothing_coef * smoothing
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()

        alpha_loss = -(self.log_alpha * (log_prob.detach() + cfg.target_entropy)).mean()
        self.alpha_opt.zero_grad(set_to_none=True)
        alpha_loss.backward()
        self.alpha_opt.step()
        clip_temperature(self.log_alpha, cfg)
        return stats | {
            "actor_loss": actor_loss.detach(),
            "smoothing": smoothing.detach(),
            "alpha": alpha,
            "entropy": -log_prob.detach().mean(),
        }

    def state_dict(self) -> dict:
        return learner_state(self)  # the critics' state holds the running statistics and their step counts

    def load_state_dict(self, state: dict) -> None:
        load_learner_state(self, state)


@contextlib.contextmanager
def frozen(module: torch.nn.Module) -> Iterator[None]:
    """The module's parameters take no gradient inside (the actor loss reads the critics, never trains them)."""
    params = [p for p in module.parameters() if p.requires_grad]
    for p in params:
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p in params:
            p.requires_grad_(True)
