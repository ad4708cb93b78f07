"""One policy step: observation in, network output, action and clamped joint targets out."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np
import torch

from a1_core.checkpoint import PolicyMetadata, load_policy
from a1_core.convention import clamp_to_limits
from a1_core.network import GaussianActor


@dataclass
class PolicyOutput:
    network_output: np.ndarray  # 24 raw outputs
    action: np.ndarray  # tanh(mean), 12 values in [-1, 1]
    joint_targets: np.ndarray  # rad, canonical order, within joint limits


class PolicyController:
    """The deterministic policy as deployed: float32 network, float64 in and out.

    The forward pass runs in numpy on a copy of the actor's weights taken here: for one observation
    a 256x256 MLP costs about 25 us this way against about 220 us through torch's dispatcher, which
    is most of the policy's share of a control step. The result equals torch's to float32 rounding
    (summation order); `actor` stays for gradients (saliency) and training.
    """

    def __init__(self, actor: GaussianActor, metadata: PolicyMetadata) -> None:
        self.actor = actor.eval()
        self.metadata = metadata
        self.layout = metadata.layout
        self.bounds = metadata.action_bounds
        self._layers = _numpy_layers(actor)

    def raw_output(self, obs: np.ndarray) -> np.ndarray:
        """The network's 24 float32 outputs for one observation (hidden layers ReLU)."""
        h = np.asarray(obs, dtype=np.float32)
        last = len(self._layers) - 1
        for i, (weight, bias) in enumerate(self._layers):
            h = weight @ h + bias
            if i < last:
                np.maximum(h, 0.0, out=h)
        return h

    @classmethod
    def load(cls, folder: str | Path) -> PolicyController:
        return cls(*load_policy(folder))

    def act(self, observation: np.ndarray) -> PolicyOutput:
        obs = np.asarray(observation, dtype=np.float64)
        if obs.shape != (self.layout.size,):
            raise ValueError(f"observation has {obs.shape} values, the policy's layout needs {self.layout.size}")
        raw = self.raw_output(obs)
        action = np.tanh(raw[: self.actor.action_dim]).astype(np.float64)
        targets = clamp_to_limits(self.bounds.to_joint_targets(action))
        return PolicyOutput(raw.astype(np.float64), action, targets)


def _numpy_layers(actor: GaussianActor) -> list[tuple[np.ndarray, np.ndarray]]:
    """(weight, bias) float32 copies of the actor's Linear layers, checked to alternate with ReLUs."""
    modules = list(actor.net)
    linears = modules[0::2]
    if not all(isinstance(m, torch.nn.Linear) for m in linears) or not all(
        isinstance(m, torch.nn.ReLU) for m in modules[1::2]
    ):
        raise TypeError(f"PolicyController expects Linear/ReLU layers, got {[type(m).__name__ for m in modules]}")
    checked = cast("list[torch.nn.Linear]", linears)  # all Linear, checked above
    with torch.no_grad():
        return [(m.weight.numpy().astype(np.float32), m.bias.numpy().astype(np.float32)) for m in checked]
