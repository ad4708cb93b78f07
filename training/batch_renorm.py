"""Batch renormalisation (Ioffe 2017) and the critics CrossQ builds from it.

Batch normalisation lets a critic train without target networks (Bhatt et al., ICLR 2024) only if the
observations and the next observations are normalised together, and only if evaluation sees the
statistics training saw. Batch renormalisation keeps the two consistent: after a warm-up of plain batch
normalisation it normalises a training batch by its own statistics and then corrects the result by
r = sigma_B / sigma and d = (mu_B - mu) / sigma (both held constant for the gradient, clipped to
[1/r_max, r_max] and [-d_max, d_max]), so its forward pass equals the running statistics' while the
gradient still flows through the batch's.
"""

from __future__ import annotations

import torch
from torch import nn

R_MAX = 3.0
D_MAX = 5.0


class BatchRenorm(nn.Module):
    """Normalises each feature of a [batch, features] input; an affine map follows (scale 1, shift 0 at start)."""

    running_mean: torch.Tensor
    running_var: torch.Tensor
    steps: torch.Tensor

    def __init__(self, features: int, momentum: float = 0.01, warmup: int = 100_000, eps: float = 1e-3) -> None:
        super().__init__()
        self.momentum, self.warmup, self.eps = momentum, warmup, eps
        self.weight = nn.Parameter(torch.ones(features))
        self.bias = nn.Parameter(torch.zeros(features))
        self.register_buffer("running_mean", torch.zeros(features))
        self.register_buffer("running_var", torch.ones(features))
        self.register_buffer("steps", torch.zeros((), dtype=torch.long))  # training batches seen

    def coefficients(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Per-feature (scale, offset) with output = x * scale + offset, the affine map included; in
        training, functions of the batch's statistics (so the gradient flows through them), and the
        running statistics are updated."""
        if not self.training:
            running_scale = self.weight * torch.rsqrt(self.running_var + self.eps)
            return running_scale, self.bias - self.running_mean * running_scale
        mean = x.mean(0)
        var = (x.square().mean(0) - mean.square()).clamp_min(0.0)
        inv_std = torch.rsqrt(var + self.eps)
        scale: torch.Tensor = inv_std * self.weight
        shift: torch.Tensor = self.bias
        if int(self.steps) >= self.warmup:
            with torch.no_grad():
                running_std = torch.sqrt(self.running_var + self.eps)
                r = (torch.reciprocal(inv_std) / running_std).clamp(1.0 / R_MAX, R_MAX)
                d = ((mean - self.running_mean) / running_std).clamp(-D_MAX, D_MAX)
            scale, shift = scale * r, shift + d * self.weight
        with torch.no_grad():
            count = x.shape[0]
            self.running_mean.lerp_(mean, self.momentum)
            self.running_var.lerp_(var * (count / max(count - 1, 1)), self.momentum)  # unbiased
            self.steps += 1
        return scale, shift - mean * scale

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        scale, offset = self.coefficients(x)
        return x * scale + offset


class RenormLinear(nn.Module):
    """BatchRenorm followed by a linear layer, the normalisation folded into the layer's weights:
    W (x * scale + offset) + b = x (W * scale)^T + (b + W offset). The same function (and gradient) as
    the two layers in sequence, without the elementwise passes over the batch, which cost more than
    the matrix product at these sizes."""

    def __init__(self, features: int, out: int, momentum: float, warmup: int) -> None:
        super().__init__()
        self.norm = BatchRenorm(features, momentum, warmup)
        self.linear = nn.Linear(features, out)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        scale, offset = self.norm.coefficients(x)
        weight = self.linear.weight * scale
        return torch.addmm(torch.addmv(self.linear.bias, self.linear.weight, offset), x, weight.t())


class BatchRenormCritic(nn.Module):
    """`n` Q-functions of (obs, action): batch renormalisation before each of three linear layers, ReLU
    between (the CrossQ critic; each pair folded into one RenormLinear). Returns Q values of shape
    [n, batch], as EnsembleCritic does."""

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        hidden: tuple[int, ...] = (256, 256),
        n: int = 2,
        momentum: float = 0.01,
        warmup: int = 100_000,
    ) -> None:
        super().__init__()

        def head() -> nn.Sequential:
            layers: list[nn.Module] = []
            width = obs_dim + action_dim
            for size in (*hidden, 1):
                layers += [RenormLinear(width, size, momentum, warmup), nn.ReLU()]
                width = size
            return nn.Sequential(*layers[:-1])  # no ReLU on the Q value

        self.heads = nn.ModuleList(head() for _ in range(n))
        self.n = n

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = torch.cat([obs, action], dim=-1)
        return torch.stack([head(x).squeeze(-1) for head in self.heads])
