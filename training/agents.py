"""The learner a run's settings name: soft actor-critic with target networks, CrossQ or DroQ."""

from __future__ import annotations

import torch

from training.crossq import CrossQ
from training.droq import DroQ
from training.sac import SAC, SACConfig


def make_agent(obs_dim: int, action_lo: torch.Tensor, action_hi: torch.Tensor, config: SACConfig) -> SAC | CrossQ:
    """`config.algorithm`'s learner: "sac" (training/sac.py), "crossq" (training/crossq.py) or "droq"
    (training/droq.py, a CrossQ subclass)."""
    if config.algorithm == "droq":
        return DroQ(obs_dim, action_lo, action_hi, config)
    if config.algorithm == "crossq":
        return CrossQ(obs_dim, action_lo, action_hi, config)
    return SAC(obs_dim, action_lo, action_hi, config)
