"""A policy's metadata (`policy.json`): what it was trained on and how its inputs are made, parsed field by field.

Kept apart from the weights (checkpoint.py) so that what only needs the settings (the launcher, the launch
file, a parameter check) reads them without importing torch.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from a1_core.actions import ActionBounds
from a1_core.convention import JOINT_NAMES
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout

FORMAT = "a1-policy/1"
WEIGHTS_FILE = "policy.safetensors"
METADATA_FILE = "policy.json"


class CheckpointError(ValueError):
    """A policy folder that cannot be used, with a message naming the problem and the fix."""


@dataclass
class PolicyMetadata:
    task: str
    layout: Layout
    action_bounds: ActionBounds
    estimator: EstimatorConfig
    hidden: tuple[int, ...] = (256, 256)
    physics_rate_hz: float = 1000.0
    produced_by: dict[str, Any] = field(default_factory=dict)

    @property
    def gait_period(self) -> float:
        return self.estimator.gait_period

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "task": self.task,
            "joint_names": list(JOINT_NAMES),
            "layout": self.layout.to_dict(),
            "action_bounds": self.action_bounds.to_dict(),
            "estimator": self.estimator.to_dict(),
            "network": {"obs_dim": self.layout.size, "hidden": list(self.hidden), "action_dim": len(JOINT_NAMES)},
            "gait_period": self.gait_period,
            "rates": {"control_hz": self.estimator.control_rate_hz, "physics_hz": self.physics_rate_hz},
            "produced_by": self.produced_by,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "policy.json") -> PolicyMetadata:
        """Parse and validate policy.json: every field's type and value, before anything is allocated."""
        if not isinstance(data, dict):
            raise CheckpointError(f"{source}: holds {type(data).__name__}, not a JSON object; re-export the policy")
        if data.get("format") != FORMAT:
            raise CheckpointError(f"{source}: format '{data.get('format')}' is not '{FORMAT}'; re-export the policy")
        names = data.get("joint_names", [])
        if not isinstance(names, list):
            raise CheckpointError(f"{source}: field 'joint_names' is {names!r}, not a list of the 12 joint names")
        if names != list(JOINT_NAMES):
            raise CheckpointError(
                f"{source}: joint order (joint_names) {names} differs from the canonical {list(JOINT_NAMES)}"
            )
        for key in ("task", "layout", "action_bounds", "estimator", "network"):
            if key not in data:
                raise CheckpointError(f"{source}: metadata lacks '{key}'; re-export the policy")
        task = _field(source, "task", lambda: _task_name(data["task"]))
        layout = _field(source, "layout", lambda: _layout(data["layout"]))
        bounds = _field(source, "action_bounds", lambda: ActionBounds.from_dict(_object(data["action_bounds"])))
        estimator = _field(source, "estimator", lambda: _estimator(data["estimator"]))
        network = _field(source, "network", lambda: _object(data["network"]))
        hidden = _field(source, "network.hidden", lambda: _hidden(network.get("hidden")))
        obs_dim = network.get("obs_dim", layout.size)
        if not _is_int(obs_dim) or obs_dim != layout.size:
            raise CheckpointError(
                f"{source}: field 'network.obs_dim' is {obs_dim!r} but the layout makes {layout.size} inputs; "
                "re-export the policy"
            )
        if network.get("action_dim", len(JOINT_NAMES)) != len(JOINT_NAMES):
            raise CheckpointError(f"{source}: field 'network.action_dim' must be {len(JOINT_NAMES)}")
        rates = _field(source, "rates", lambda: _object(data.get("rates", {})))
        physics = rates.get("physics_hz", 1000.0)
        if not _is_number(physics) or not math.isfinite(physics) or physics <= 0:
            raise CheckpointError(f"{source}: field 'rates.physics_hz' must be a positive number, not {physics!r}")
        control = rates.get("control_hz", estimator.control_rate_hz)
        if not _is_number(control) or abs(control - estimator.control_rate_hz) > 1e-9:
            raise CheckpointError(
                f"{source}: field 'rates.control_hz' {control!r} differs from estimator.control_rate_hz "
                f"{estimator.control_rate_hz:g}; re-export the policy"
            )
        produced_by = data.get("produced_by", {})
        if not isinstance(produced_by, dict):
            raise CheckpointError(f"{source}: field 'produced_by' must be a JSON object")
        return cls(task, layout, bounds, estimator, hidden, float(physics), dict(produced_by))


FLOAT_DTYPES = ("F32", "F64")  # safetensors' names of the weight types a network may hold (cast to float32)
MAX_HIDDEN_WIDTH = 4096  # wider layers are refused before anything is allocated
MAX_HIDDEN_LAYERS = 8


def _field(source: str, name: str, parse: Callable[[], Any]) -> Any:
    """parse(), with any error turned into one line naming the file and the field."""
    try:
        return parse()
    except CheckpointError:
        raise
    except (KeyError, TypeError, ValueError) as err:
        reason = f"lacks {err}" if isinstance(err, KeyError) else str(err)
        raise CheckpointError(f"{source}: field '{name}': {reason}; fix the field or re-export the policy") from None


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _object(value: object) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise TypeError(f"must be a JSON object, not {type(value).__name__}")
    return value


def _task_name(value: object) -> str:
    from a1_core.tasks import TASKS

    if not isinstance(value, str) or value not in TASKS:
        raise ValueError(f"{value!r} is not a task ({', '.join(TASKS)})")
    return value


def _layout(value: object) -> Layout:
    data = _object(value)
    states = data["states"]
    if not isinstance(states, list) or not all(isinstance(s, str) for s in states):
        raise TypeError("states must be a list of state names")
    if not isinstance(data.get("phase", False), bool):
        raise TypeError("phase must be true or false")
    for key, low in (("history_length", 0), ("history_spacing", 1)):
        if key in data and (not _is_int(data[key]) or data[key] < low):
            raise ValueError(f"{key} must be an integer >= {low}, not {data[key]!r}")
    return Layout.from_dict(data)


def _estimator(value: object) -> EstimatorConfig:
    """Every setting stated: the policy owns how its inputs are made, so none is taken from today's defaults."""
    data = _object(value)
    stated = set(data) | ({"filter_rate_hz"} if "rate_hz" in data else set())  # the legacy name of the rate
    missing = sorted(set(EstimatorConfig().to_dict()) - stated)
    if missing:
        raise ValueError(f"does not state {', '.join(missing)}, which the policy was trained with")
    for key in ("contact_mode", "velocity_source"):
        if key in data and not isinstance(data[key], str):
            raise TypeError(f"{key} must be a string, not {data[key]!r}")
    return EstimatorConfig.from_dict(data)  # which refuses a number outside its range, by name


def _hidden(value: object) -> tuple[int, ...]:
    if (
        not isinstance(value, list)
        or not 1 <= len(value) <= MAX_HIDDEN_LAYERS
        or not all(_is_int(h) and 1 <= h <= MAX_HIDDEN_WIDTH for h in value)
    ):
        raise ValueError(
            f"must list 1 to {MAX_HIDDEN_LAYERS} layer widths, integers in 1..{MAX_HIDDEN_WIDTH}, not {value!r}"
        )
    return tuple(value)
