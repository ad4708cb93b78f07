"""The learner a run's settings name: soft actor-critic with target networks, CrossQ or DroQ."""

from __future__ import annotations

import torch

from training.crossq import CrossQ
from training.droq import DroQ
from training.mirror import SampleMirror
from training.sac import SAC, SACConfig


def make_agent(
    obs_dim: int,
    action_lo: torch.Tensor,
    action_hi: torch.Tensor,
    config: SACConfig,
    actor_positions: tuple[int, ...] | None = None,
    mirror: SampleMirror | None = None,
) -> SAC | CrossQ:
    """`config.algorithm`'s learner: "sac" (training/sac.py), "crossq" (training/crossq.py) or "droq"
    (training/droq.py, a CrossQ subclass). `actor_positions`: the actor reads only these of the `obs_dim`
    observed values (SAC only; RunConfig.critic_states); `mirror`: of the observed values, for SAC's symmetry loss."""
    if actor_positions is not None and config.algorithm != "sac":
        raise ValueError(f"an actor on fewer inputs than its critics is for SAC, not {config.algorithm}")
    if config.algorithm == "droq":
        return DroQ(obs_dim, action_lo, action_hi, config)
    if config.algorithm == "crossq":
        return CrossQ(obs_dim, action_lo, action_hi, config)
    return SAC(obs_dim, action_lo, action_hi, config, actor_positions, mirror)
