"""Twin Q critics sharing calls: one wide first layer for both heads, then per-head layers.

On a CPU, one [in, 2*256] matmul beats two [in, 256] ones, and per-head 2-D matmuls beat batched
bmm (which MKL runs slowly at these sizes); the benchmark in bench/ measures the difference.
"""

from __future__ import annotations

import math

import torch
from torch import nn


class EnsembleCritic(nn.Module):
    """`n` independent MLP Q-functions of (obs, action) with two hidden layers."""

    def __init__(self, obs_dim: int, action_dim: int, hidden: tuple[int, ...] = (256, 256), n: int = 2) -> None:
        super().__init__()
        if len(hidden) != 2:
            raise ValueError("EnsembleCritic has exactly two hidden layers")
        h1, h2 = hidden
        fan_in = obs_dim + action_dim

        def uniform(shape: tuple[int, ...], fan: int) -> nn.Parameter:
            bound = 1.0 / math.sqrt(fan)  # nn.Linear's default initialisation
            return nn.Parameter(torch.empty(shape).uniform_(-bound, bound))

        self.w1 = uniform((fan_in, n * h1), fan_in)
        self.b1 = uniform((n * h1,), fan_in)
        self.w2 = nn.ParameterList([uniform((h1, h2), h1) for _ in range(n)])
        self.b2 = nn.ParameterList([uniform((h2,), h1) for _ in range(n)])
        self.w3 = uniform((n, h2), h2)
        self.b3 = uniform((n,), h2)
        self.n, self.h1, self.action_dim = n, h1, action_dim

    def forward(self, obs: torch.Tensor, action: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        """Q values, shape [n, batch]. `detach_params` lets the actor loss skip critic weight gradients."""

        def p(t: torch.Tensor) -> torch.Tensor:
            return t.detach() if detach_params else t

        x = torch.cat([obs, action], dim=-1)
        hidden = torch.relu(torch.addmm(p(self.b1), x, p(self.w1))).split(self.h1, dim=-1)
        out = []
        for i in range(self.n):
            h = torch.relu(torch.addmm(p(self.b2[i]), hidden[i], p(self.w2[i])))
            out.append(h @ p(self.w3[i]) + p(self.b3[i]))
        return torch.stack(out)
