"""The learner a run's settings name: soft actor-critic with target networks, or CrossQ."""

from __future__ import annotations

import torch

from training.crossq import CrossQ
from training.sac import SAC, SACConfig


def make_agent(obs_dim: int, action_lo: torch.Tensor, action_hi: torch.Tensor, config: SACConfig) -> SAC | CrossQ:
    """`config.algorithm`'s learner: "sac" (training/sac.py) or "crossq" (training/crossq.py)."""
    if config.algorithm == "crossq":
        return CrossQ(obs_dim, action_lo, action_hi, config)
    return SAC(obs_dim, action_lo, action_hi, config)
