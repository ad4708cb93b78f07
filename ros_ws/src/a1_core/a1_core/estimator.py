"""Feedback-state estimator: raw sensors in, filtered states and a layout's observation out.

The states pass a first-order Butterworth low-pass at the sensor rate (`filter_rate_hz`, 500 Hz by
default: a 10 Hz cutoff then means what the paper means), sample by sample; the policy, the history
and the phase advance once per control step, taking the filter's output at the control instant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from a1_core.contact import CONTACT_MODES
from a1_core.filters import ButterworthLowPass
from a1_core.layouts import Layout
from a1_core.observation import ObservationBuilder
from a1_core.sensors import RawSensors
from a1_core.settings import check_ranges, setting
from a1_core.states import STATE_NAMES, STATE_SIZE, ContactModel, compute_state_matrix, phase_vector, split_states
from a1_core.velocity import LegImuVelocityEstimator

VELOCITY_SOURCES = ("odometry", "estimated")


@dataclass
class EstimatorConfig:
    """How feedback states are made: filter, contact model, velocity source, phase clock."""

    filter_rate_hz: float = setting(
        500.0, "sensor samples per second that pass the state filters (Hz)", 0.0, 1e5, above=True
    )
    cutoff_hz: float = setting(10.0, "state filters' cutoff (Hz), below half the filter rate", 0.0, 5e4, above=True)
    contact_mode: str = setting("sigmoid", f"foot contact from the force: {', '.join(CONTACT_MODES)}")
    velocity_source: str = setting(
        "odometry", f"base velocity from: {', '.join(VELOCITY_SOURCES)} (odometry: the truth in simulation)"
    )
    gait_period: float = setting(0.48, "phase clock period (s)", 0.0, 100.0, above=True)
    control_rate_hz: float = setting(25.0, "control steps per second (Hz)", 0.0, 1e4, above=True)
    contact: ContactModel = field(init=False)

    def __post_init__(self) -> None:
        check_ranges(self, "estimator")
        ratio = self.filter_rate_hz / self.control_rate_hz
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"filter_rate_hz {self.filter_rate_hz:g} must be a whole multiple of the control rate "
                f"{self.control_rate_hz:g} Hz"
            )
        if not 0.0 < self.cutoff_hz < self.filter_rate_hz / 2.0:
            raise ValueError(
                f"cutoff_hz {self.cutoff_hz:g} must lie below the Nyquist limit {self.filter_rate_hz / 2:g} Hz "
                f"of filter_rate_hz {self.filter_rate_hz:g}"
            )
        if self.velocity_source not in VELOCITY_SOURCES:
            raise ValueError(f"velocity_source '{self.velocity_source}' must be one of {VELOCITY_SOURCES}")
        self.contact = ContactModel(mode=self.contact_mode)

    @property
    def samples_per_control(self) -> int:
        """Filtered sensor samples per control step (the last one at the control instant)."""
        return int(round(self.filter_rate_hz / self.control_rate_hz))

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out.pop("contact")
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EstimatorConfig:
        data = dict(data)
        if "rate_hz" in data and "filter_rate_hz" not in data:
            # policies saved before the filter ran at the sensor rate: it ran once per control step
            data["filter_rate_hz"] = data.pop("rate_hz")
        allowed = {"filter_rate_hz", "cutoff_hz", "contact_mode", "velocity_source", "gait_period", "control_rate_hz"}
        unknown = set(data) - allowed
        if unknown:
            raise ValueError(f"unknown estimator settings {sorted(unknown)}; known: {sorted(allowed)}")
        return cls(**data)


def settings_mismatch(trained: EstimatorConfig, running: dict[str, Any]) -> str | None:
    """How a running estimator's settings differ from those a policy was trained with (None: they agree)."""
    wanted = trained.to_dict()
    differences = [
        f"{key} is {running.get(key)!r} where the policy was trained with {value!r}"
        for key, value in wanted.items()
        if running.get(key) != value
    ]
    return "; ".join(differences) or None


class FeedbackEstimator:
    """Turns raw sensor samples into filtered feedback states and one observation per control step."""

    def __init__(self, config: EstimatorConfig | None = None, layout: Layout | None = None) -> None:
        self.config = config or EstimatorConfig()
        self.layout = layout or Layout.named("full")
        # one filter over the nine states side by side: elementwise the same arithmetic as nine filters
        self._filter = ButterworthLowPass(self.config.cutoff_hz, self.config.filter_rate_hz, STATE_SIZE)
        self._velocity = LegImuVelocityEstimator()
        self._history = ObservationBuilder(self.layout)
        self.step_count = 0
        self.states: dict[str, np.ndarray] = {}
        self.last_velocity_world = np.zeros(3)

    def _velocities_world(self, samples: Sequence[RawSensors], reset: bool) -> np.ndarray:
        """World-frame base velocity of each sample, from the configured source."""
        if self.config.velocity_source == "odometry":
            return np.array([r.base_linear_velocity for r in samples], dtype=np.float64)
        out = [self._velocity.reset(samples[0]) if reset else self._velocity.update(samples[0])]
        out.extend(self._velocity.update(raw) for raw in samples[1:])
        return np.array(out)

    def reset(self, raw: RawSensors, step: int = 0) -> np.ndarray:
        """Start an episode: the filter takes the first sample as its state; returns observation `step` (0, or the
        control step a recording that missed the episode's start begins at: the phase clock starts there)."""
        velocities = self._velocities_world([raw], reset=True)
        self.last_velocity_world = velocities[-1]
        row = self._filter.reset(compute_state_matrix([raw], velocities, self.config.contact)[0])
        self.states = split_states(row)
        self._history.reset(self.states)
        self.step_count = step
        return self.observation()

    def prefilter(self, samples: Sequence[RawSensors]) -> None:
        """Pass samples of the current control period through the filters ahead of its control instant, oldest
        first; `update` then takes the rest. Samples that arrive one by one (realtime) go through in one call once
        the sample before the instant is in, so the instant, which a policy waits for, filters only its own; the
        numbers are those of one `update` over the whole period."""
        if samples:
            self._pass_filters(samples)

    def _pass_filters(self, samples: Sequence[RawSensors]) -> np.ndarray | None:
        """The samples through the velocity source and the state filter, oldest first; the last filtered row."""
        velocities = self._velocities_world(samples, reset=False)
        self.last_velocity_world = velocities[-1]
        row = None
        for row_in in compute_state_matrix(samples, velocities, self.config.contact):
            row = self._filter.step(row_in)
        return row

    def update(self, samples: RawSensors | Sequence[RawSensors]) -> np.ndarray:
        """Take the sensor samples of one control period, oldest first, the last at the control instant
        (`config.samples_per_control` of them, fewer if some were lost, less those given to `prefilter`);
        returns the new observation."""
        batch = [samples] if isinstance(samples, RawSensors) else list(samples)
        if not batch:
            raise ValueError("a control step needs at least the sample at its control instant")
        row = self._pass_filters(batch)
        if row is None:  # compute_state_matrix gives one row per sample and `batch` is not empty
            raise RuntimeError("no state row for a non-empty batch")
        self.states = split_states(row)
        self._history.push(self.states)
        self.step_count += 1
        return self.observation()

    def phase(self) -> np.ndarray:
        return phase_vector(self.step_count, self.config.gait_period, self.config.control_rate_hz)

    def observation(self, layout: Layout | None = None) -> np.ndarray:
        """The observation vector of `layout` (default: the estimator's own)."""
        return self._history.observation(self.phase(), layout)


__all__ = ["EstimatorConfig", "FeedbackEstimator", "STATE_NAMES"]
