"""DroQ (Hiraoka et al., ICLR 2022): soft actor-critic whose two critics regularise themselves with dropout and
layer normalisation, so that many critic updates per environment step (the update-to-data ratio) improve the
critics instead of overfitting them; the actor and temperature move once per `policy_delay` critic updates
(set equal to the ratio: once per environment step). "A Walk in the Park" (Smith, Kostrikov, Levine 2022)
taught a real A1 to walk with it.

Target critics follow by Polyak averaging and keep their dropout on, as the critics do when they are trained.
Shares CrossQ's actor, temperature, smoothing loss and update order (training/crossq.py); only the critics and
their loss differ. Written once, with autograd.
"""

from __future__ import annotations

import copy

import torch
from torch import nn

from training.crossq import CrossQ
from training.replay import Batch
from training.sac import SACConfig


class DropoutCritic(nn.Module):
    """`n` Q-functions of (obs, action): Linear, Dropout, LayerNorm, ReLU per hidden layer, then Linear.
    Returns Q values of shape [n, batch], as EnsembleCritic does."""

    def __init__(
        self, obs_dim: int, action_dim: int, hidden: tuple[int, ...] = (256, 256), n: int = 2, dropout: float = 0.01
    ) -> None:
        super().__init__()

        def head() -> nn.Sequential:
            layers: list[nn.Module] = []
            width = obs_dim + action_dim
            for size in hidden:
                layers += [nn.Linear(width, size), nn.Dropout(dropout), nn.LayerNorm(size), nn.ReLU()]
                width = size
            layers.append(nn.Linear(width, 1))
            return nn.Sequential(*layers)

        self.heads = nn.ModuleList(head() for _ in range(n))

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = torch.cat([obs, action], dim=-1)
        return torch.stack([head(x).squeeze(-1) for head in self.heads])


class DroQ(CrossQ):
    name = "DroQ"

    def __init__(self, obs_dim: int, action_lo: torch.Tensor, action_hi: torch.Tensor, config: SACConfig) -> None:
        super().__init__(obs_dim, action_lo, action_hi, config)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self._critic_params: list[torch.Tensor] = list(self.critic.parameters())
        self._target_params: list[torch.Tensor] = list(self.critic_target.parameters())

    def _make_critic(self, obs_dim: int, action_dim: int, widths: tuple[int, ...]) -> nn.Module:
        return DropoutCritic(obs_dim, action_dim, widths, dropout=self.config.dropout)

    def _critic_loss(self, batch: Batch, alpha: torch.Tensor) -> torch.Tensor:
        """The soft Bellman error against the target critics (dropout on in both)."""
        with torch.no_grad():
            next_action, next_log_prob, _ = self.actor.sample(batch.next_obs)
            q_next = self.critic_target(batch.next_obs, next_action).min(0).values
            target = batch.reward + self.config.discount * (1.0 - batch.done) * (q_next - alpha * next_log_prob)
        self.critic.train()
        return (self.critic(batch.obs, batch.action) - target).square().mean(1).sum()

    def _after_critic_step(self) -> None:
        with torch.no_grad():
            torch._foreach_lerp_(self._target_params, self._critic_params, self.config.tau)

    def _critic_for_actor(self) -> None:
        """The actor reads the critics as they train (dropout on)."""
        self.critic.train()

    def state_dict(self) -> dict:
        return {**super().state_dict(), "critic_target": self.critic_target.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.critic_target.load_state_dict(state["critic_target"])
