"""The policy network: a Gaussian MLP actor whose deterministic action is tanh(mean)."""

from __future__ import annotations

import torch
from torch import nn

from a1_core.convention import NUM_JOINTS

LOG_STD_MIN = -20.0
LOG_STD_MAX = 2.0


class GaussianActor(nn.Module):
    """obs -> 12 action means and 12 log standard deviations (hidden layers ReLU).

    The network output is 24 values; `deterministic` is tanh of the means, in [-1, 1].
    """

    def __init__(
        self,
        obs_dim: int,
        hidden: tuple[int, ...] = (256, 256),
        action_dim: int = NUM_JOINTS,
        log_std_min: float = LOG_STD_MIN,
    ) -> None:
        """`log_std_min` only shapes training's exploration noise (the paper's recipe clips at -10);
        the deployed deterministic action never reads it, so checkpoints do not store it."""
        super().__init__()
        layers: list[nn.Module] = []
        width = obs_dim
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        layers.append(nn.Linear(width, 2 * action_dim))
        self.net = nn.Sequential(*layers)
        self.obs_dim = obs_dim
        self.action_dim = action_dim
        self.hidden = tuple(hidden)
        self.log_std_min = float(log_std_min)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        out = self.net(obs)
        mean, log_std = out.split(self.action_dim, dim=-1)
        return mean, log_std.clamp(self.log_std_min, LOG_STD_MAX)

    def raw_output(self, obs: torch.Tensor) -> torch.Tensor:
        """The 24 unprocessed outputs (means, then unclamped log-stds), as PolicyStep records them."""
        return self.net(obs)

    def deterministic(self, obs: torch.Tensor) -> torch.Tensor:
        """F(x) = tanh(mean(x)): the action the robot executes and saliency differentiates."""
        return torch.tanh(self.net(obs)[..., : self.action_dim])

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Reparameterised tanh-Gaussian sample, its log-probability, and tanh(mean)."""
        mean, log_std = self(obs)
        std = log_std.exp()
        pre = mean + std * torch.randn_like(mean)
        action = torch.tanh(pre)
        # log N(pre) - log(1 - tanh^2), the latter in the stable softplus form
        log_prob = (-0.5 * ((pre - mean) / std) ** 2 - log_std - 0.5 * torch.log(torch.tensor(2 * torch.pi))).sum(-1)
        log_prob = log_prob - (2 * (torch.log(torch.tensor(2.0)) - pre - nn.functional.softplus(-2 * pre))).sum(-1)
        return action, log_prob, torch.tanh(mean)
