"""Policy checkpoints: safetensors weights plus JSON metadata; loading never executes code.

A policy folder holds `policy.safetensors` and `policy.json`. The metadata (policy_metadata.py) carries
everything a deployment needs to rebuild the exact observation and action mapping: input layout,
estimator settings, action bounds, joint order, task, gait period, rates and provenance.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import cast

import numpy as np
import torch
from safetensors import safe_open
from safetensors.torch import load_file, save_file

from a1_core.actions import ActionBounds
from a1_core.convention import JOINT_NAMES
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.network import GaussianActor
from a1_core.policy_metadata import (
    FLOAT_DTYPES,
    FORMAT,
    METADATA_FILE,
    WEIGHTS_FILE,
    CheckpointError,
    PolicyMetadata,
)

__all__ = ["CheckpointError", "PolicyMetadata", "expected_shapes", "load_policy", "save_policy", "standing_policy"]


def expected_shapes(obs_dim: int, hidden: tuple[int, ...], action_dim: int = len(JOINT_NAMES)) -> dict[str, tuple]:
    """The weight shapes of GaussianActor(obs_dim, hidden), computed without building it."""
    shapes: dict[str, tuple] = {}
    widths = [obs_dim, *hidden, 2 * action_dim]
    for index, (fan_in, fan_out) in enumerate(zip(widths[:-1], widths[1:], strict=True)):
        shapes[f"net.{2 * index}.weight"] = (fan_out, fan_in)
        shapes[f"net.{2 * index}.bias"] = (fan_out,)
    return shapes


def save_policy(folder: str | Path, actor: GaussianActor, metadata: PolicyMetadata) -> Path:
    """Write weights and metadata to `folder` (created if needed)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if actor.obs_dim != metadata.layout.size:
        raise CheckpointError(f"actor input {actor.obs_dim} does not match layout size {metadata.layout.size}")
    tensors = {name: t.detach().to(torch.float32).contiguous().cpu() for name, t in actor.state_dict().items()}
    save_file(tensors, str(folder / WEIGHTS_FILE), metadata={"format": FORMAT})
    (folder / METADATA_FILE).write_text(json.dumps(metadata.to_dict(), indent=2) + "\n")
    return folder


def load_policy(folder: str | Path) -> tuple[GaussianActor, PolicyMetadata]:
    """Load a policy folder; raises CheckpointError with a one-line reason on any problem."""
    folder = Path(folder)
    meta_path, weights_path = folder / METADATA_FILE, folder / WEIGHTS_FILE
    if not meta_path.is_file() or not weights_path.is_file():
        raise CheckpointError(f"{folder} is not a policy folder: it needs {METADATA_FILE} and {WEIGHTS_FILE}")
    try:
        data = json.loads(meta_path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise CheckpointError(f"{meta_path}: not UTF-8 text, so not a policy.json; re-export the policy") from None
    except json.JSONDecodeError as err:
        raise CheckpointError(f"{meta_path}: not valid JSON ({err.msg} at line {err.lineno})") from None
    metadata = PolicyMetadata.from_dict(data, str(meta_path))
    expected = expected_shapes(metadata.layout.size, metadata.hidden)
    try:
        with safe_open(str(weights_path), framework="pt") as handle:  # reads the header only
            found = {name: tuple(handle.get_slice(name).get_shape()) for name in handle.keys()}  # noqa: SIM118
            kinds = {name: handle.get_slice(name).get_dtype() for name in handle.keys()}  # noqa: SIM118
        odd = {name: kind for name, kind in kinds.items() if kind not in FLOAT_DTYPES}
        if odd:
            raise CheckpointError(
                f"{weights_path}: weights {odd} are not F32 or F64, the types a policy holds; re-export the policy"
            )
        if expected != found:
            raise CheckpointError(
                f"{weights_path}: weights {found} do not fit layout size {metadata.layout.size} "
                f"with hidden {list(metadata.hidden)} (expected {expected}); re-export the policy"
            )
        tensors = load_file(str(weights_path))
    except CheckpointError:
        raise
    except Exception as err:  # safetensors raises several types for corrupt files
        raise CheckpointError(f"{weights_path}: unreadable safetensors file ({err})") from None
    for name, tensor in tensors.items():
        if not bool(torch.isfinite(tensor).all()):
            count = int((~torch.isfinite(tensor)).sum())
            raise CheckpointError(
                f"{weights_path}: tensor '{name}' holds {count} non-finite values; the policy is corrupt, "
                "re-export or retrain it"
            )
    actor = GaussianActor(metadata.layout.size, metadata.hidden)
    actor.load_state_dict(tensors)
    actor.eval()
    return actor, metadata


def standing_policy(task: str, layout: Layout, bounds: ActionBounds, estimator: EstimatorConfig) -> GaussianActor:
    """A network whose deterministic action is the nominal standing pose for any input.

    Used by the demo and tests before trained policies exist: output weights zero, biases set so
    that tanh(mean) maps onto the nominal joint angles.
    """
    from a1_core.convention import NOMINAL_POSE

    actor = GaussianActor(layout.size)
    target = np.clip(bounds.to_action(NOMINAL_POSE), -0.999, 0.999)
    with torch.no_grad():
        last = cast(torch.nn.Linear, actor.net[-1])  # GaussianActor's output layer
        last.weight.zero_()
        last.bias[: actor.action_dim] = torch.as_tensor(np.arctanh(target), dtype=torch.float32)
        last.bias[actor.action_dim :] = -5.0
    return actor
