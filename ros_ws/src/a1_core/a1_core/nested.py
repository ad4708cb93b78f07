"""Nested settings as dotted names (`sac.hidden`), the form ROS parameters and setting comparisons use."""

from __future__ import annotations

from typing import Any


def flatten(values: dict, prefix: str = "") -> dict[str, Any]:
    """{"sac": {"hidden": x}} -> {"sac.hidden": x}; values that are not dicts are kept as they are."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, dict):
            out |= flatten(value, f"{prefix}{key}.")
        else:
            out[f"{prefix}{key}"] = value
    return out
