"""Settings that say what they are: a dataclass field with its meaning and, for a number, its range, written once.

The config dataclasses (simulator, estimator) declare their fields with `setting(...)`; `check_ranges` refuses
a value outside them, and the nodes declare each field as a ROS parameter whose descriptor carries the same
description and range (a1_ros.node_params.dataclass_params). No ROS imports.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, Field, field, fields, is_dataclass
from typing import Any

DESCRIPTION, LOW, HIGH, ABOVE = "description", "low", "high", "above"


def setting(
    default: Any = MISSING,
    description: str = "",
    low: float | None = None,
    high: float | None = None,
    *,
    above: bool = False,
    default_factory: Any = MISSING,
) -> Any:
    """A dataclass field with its description and, for a number, the range [low, high] (`above`: low itself is
    refused). A ROS range is inclusive, so a parameter descriptor shows [low, high] and the check refuses low."""
    if (low is None) != (high is None):
        raise ValueError("give both ends of a setting's range, or neither")
    metadata = {DESCRIPTION: description, LOW: low, HIGH: high, ABOVE: above}
    if default_factory is not MISSING:
        return field(default_factory=default_factory, metadata=metadata)
    return field(default=default, metadata=metadata)


def described(f: Field) -> tuple[str, float | None, float | None, bool]:
    """A field's description, range and whether its low end is refused ('' and no range if it has none)."""
    meta = f.metadata
    return meta.get(DESCRIPTION, ""), meta.get(LOW), meta.get(HIGH), bool(meta.get(ABOVE, False))


def check_ranges(obj: Any, what: str) -> None:
    """Refuse, by name, a number field outside its declared range (or not a finite number); nested settings too."""
    for f in fields(obj):
        if not f.init:  # derived from the others (and not made yet while __post_init__ checks)
            continue
        value = getattr(obj, f.name)
        if is_dataclass(value):
            check_ranges(value, f"{what} {f.name}")
            continue
        _, low, high, above = described(f)
        if low is None or high is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ValueError(f"{what} setting {f.name} is {value!r}, not a finite number")
        if value < low or value > high or (above and value == low):
            span = f"({low:g}, {high:g}]" if above else f"[{low:g}, {high:g}]"
            raise ValueError(f"{what} setting {f.name} is {value!r}; it must lie in {span}")
