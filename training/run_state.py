"""What a training checkpoint holds, written once: the light state (committed with a policy) and the full state
(`state.pt`, outside the repository) that adds the replay buffers and RNG states.

Every value is a tensor, a string or a dict of them, so `torch.load(..., weights_only=True)` reads a checkpoint
without executing code. States saved by older versions lack the later counters and keys; they load with zeros.
"""

from __future__ import annotations

import json
from dataclasses import astuple, dataclass, fields
from typing import TypedDict

import numpy as np
import torch

from training.replay import ReplayBuffer

STATE_FILE = "state.pt"  # a run folder's full state


@dataclass
class Counters:
    """The run's progress counters, stored as one int64 tensor in this order."""

    env_steps: int = 0
    episodes: int = 0
    resumes: int = 0
    epochs: int = 0  # (states saved before the epoch loop lack it)
    owed_updates: int = 0  # updates due for data already collected (the overlapped epoch loop)
    actor_hold_until: int = 0  # env steps before which updates train the critics only (light continuation)

    def to_tensor(self) -> torch.Tensor:
        return torch.tensor(astuple(self), dtype=torch.int64)

    @classmethod
    def from_tensor(cls, values: torch.Tensor) -> Counters:
        known = [int(v) for v in values][: len(fields(cls))]
        return cls(*known)


class LightState(TypedDict, total=False):
    """Networks, optimisers, temperature and counters: enough to continue a run with a refilled buffer."""

    config: str  # the RunConfig as JSON
    sac: dict  # the learner's state_dict (training.sac.learner_state)
    counters: torch.Tensor  # Counters
    wall_s: torch.Tensor  # float64 scalar: wall time trained so far
    best_return: torch.Tensor  # float64 scalar: the best mean test return, which chose best/
    validation_starts: str  # digest of the starts that return was measured on (training.collect)
    curriculum: torch.Tensor  # float64 [target speed, episodes at that speed]


class FullState(LightState, total=False):
    """A light state plus what an exact resume needs."""

    torch_rng: torch.Tensor
    recent: torch.Tensor  # float64 [n, 3]: (return, length, speed) of the recent episodes
    buffer: dict[str, torch.Tensor]  # the replay buffer's filled part
    buffer_rng: str  # its sampling RNG state (JSON)
    demo_buffer: dict[str, torch.Tensor]  # demonstrations kept apart, when the run has them
    demo_buffer_rng: str


LIGHT_KEYS = frozenset(LightState.__annotations__)
FULL_KEYS = frozenset(FullState.__annotations__) | LIGHT_KEYS


def buffer_state(buffer: ReplayBuffer) -> tuple[dict[str, torch.Tensor], str]:
    """A replay buffer's filled part and its sampling RNG state, as a checkpoint holds them."""
    return (
        {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in buffer.state().items()},
        json.dumps(buffer.rng.bit_generator.state),
    )


def load_buffer(state: dict, key: str, buffer: ReplayBuffer) -> None:
    """The inverse of `buffer_state`, from the checkpoint's `key` and `key`_rng."""
    buffer.load_state({k: v.numpy() for k, v in state[key].items()})
    buffer.rng.bit_generator.state = json.loads(state[f"{key}_rng"])
