"""Mapping of normalised actions in [-1, 1] onto joint targets.

q = lo + (a + 1)(hi - lo) / 2, then, where the policy declares one, a per-joint clip to
[clip_lower, clip_upper]. The project's first policies map onto the task's bounds directly (no
clip); the paper maps onto each joint's full range and clips the task's bounds afterwards (hip roll
+-0.087 rad for trotting), so most hip-roll actions saturate there. Both are one object, stored in
policy.json, applied by the rollout, the policy node and the training environment alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from a1_core import convention as cv

PAPER_HIP_PITCH_FLOOR = -2.7923  # rad (-160 deg): the authors clip hip pitch here after the full-range map


def _check_range(what: str, lower: tuple[float, ...], upper: tuple[float, ...]) -> None:
    """12 finite lower and upper values in canonical order, joint lower <= lower < upper <= joint upper."""
    lo, hi = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
    if lo.shape != (cv.NUM_JOINTS,) or hi.shape != (cv.NUM_JOINTS,):
        raise ValueError(f"{what} need 12 lower and 12 upper values in canonical joint order")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError(f"{what} must be finite numbers")
    if not (np.all(lo < hi) and np.all(lo >= cv.JOINT_LOWER - 1e-9) and np.all(hi <= cv.JOINT_UPPER + 1e-9)):
        raise ValueError(f"{what} must satisfy joint lower <= lower < upper <= joint upper")


@dataclass(frozen=True)
class ActionBounds:
    """Per-joint target range the action maps onto (canonical order, inside the joint limits), and an
    optional per-joint clip applied after the map."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    clip_lower: tuple[float, ...] | None = None
    clip_upper: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        _check_range("action bounds", self.lower, self.upper)
        if (self.clip_lower is None) != (self.clip_upper is None):
            raise ValueError("an action clip needs both clip_lower and clip_upper")
        if self.clip_lower is not None and self.clip_upper is not None:
            _check_range("action clip bounds", self.clip_lower, self.clip_upper)

    @classmethod
    def joint_limits(cls, hip_roll: float | None = None) -> ActionBounds:
        """The full joint ranges, optionally with hip roll limited to +-`hip_roll` rad (mapped onto)."""
        lo, hi = _hip_roll_limited(hip_roll)
        return cls(tuple(lo.tolist()), tuple(hi.tolist()))

    @classmethod
    def full_range_clipped(cls, hip_roll: float | None = None) -> ActionBounds:
        """The paper's mapping: onto each joint's full range, then hip roll clipped to +-`hip_roll` rad
        (the whole range when None) and hip pitch to at least -160 deg, as the authors' training does."""
        lo, hi = _hip_roll_limited(hip_roll)
        lo[1::3] = np.maximum(lo[1::3], PAPER_HIP_PITCH_FLOOR)
        return cls(
            tuple(cv.JOINT_LOWER.tolist()), tuple(cv.JOINT_UPPER.tolist()), tuple(lo.tolist()), tuple(hi.tolist())
        )

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ActionBounds:
        """The inverse of `to_dict`; raises KeyError for a missing field and ValueError for a bad one."""
        clip = data.get("clip")
        values = [data["lower"], data["upper"]]
        if clip is not None:
            values += [clip["lower"], clip["upper"]]
        if not all(isinstance(v, list) and all(_is_number(x) for x in v) for v in values):
            raise ValueError("action_bounds: lower, upper (and clip.lower, clip.upper) must be lists of numbers")
        converted = [tuple(float(x) for x in v) for v in values]
        return cls(*converted) if clip is not None else cls(converted[0], converted[1])

    @property
    def lo(self) -> np.ndarray:
        return np.asarray(self.lower)

    @property
    def hi(self) -> np.ndarray:
        return np.asarray(self.upper)

    @property
    def target_lo(self) -> np.ndarray:
        """The lowest joint target this mapping can produce, per joint."""
        return self.lo if self.clip_lower is None else np.maximum(self.lo, np.asarray(self.clip_lower))

    @property
    def target_hi(self) -> np.ndarray:
        """The highest joint target this mapping can produce, per joint."""
        return self.hi if self.clip_upper is None else np.minimum(self.hi, np.asarray(self.clip_upper))

    def map_unclipped(self, action: np.ndarray) -> np.ndarray:
        """The linear map alone (actions clipped to [-1, 1] first), before any per-joint clip."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        return self.lo + (a + 1.0) * (self.hi - self.lo) / 2.0

    def to_joint_targets(self, action: np.ndarray) -> np.ndarray:
        """Joint targets (rad) from actions in [-1, 1]: out-of-range actions are clipped first, then the
        linear map, then the per-joint clip where one is declared."""
        q = self.map_unclipped(action)
        if self.clip_lower is None:
            return q
        return np.clip(q, np.asarray(self.clip_lower), np.asarray(self.clip_upper))

    def to_action(self, joint_targets: np.ndarray) -> np.ndarray:
        """Inverse of the linear map, for tests and for open-loop replay of recorded targets."""
        return 2.0 * (np.asarray(joint_targets) - self.lo) / (self.hi - self.lo) - 1.0

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"lower": list(self.lower), "upper": list(self.upper)}
        if self.clip_lower is not None and self.clip_upper is not None:
            out["clip"] = {"lower": list(self.clip_lower), "upper": list(self.clip_upper)}
        return out


def _hip_roll_limited(hip_roll: float | None) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = cv.JOINT_LOWER.copy(), cv.JOINT_UPPER.copy()
    if hip_roll is not None:
        lo[0::3] = np.maximum(lo[0::3], -hip_roll)
        hi[0::3] = np.minimum(hi[0::3], hip_roll)
    return lo, hi


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)
