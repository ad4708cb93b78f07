"""Observation vectors from filtered states: current sample, optional history, optional phase.

The estimator (training, offline tools) and the policy node both build observations here, so a
policy sees the same vector whichever process assembles it.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from a1_core.layouts import Layout


class ObservationBuilder:
    """Keeps the filtered-state samples a layout's history needs and assembles observations."""

    def __init__(self, layout: Layout, depth: int | None = None) -> None:
        self.layout = layout
        needed = layout.history_length * layout.history_spacing + 1
        self._samples: deque[dict[str, np.ndarray]] = deque(maxlen=max(needed, depth or 1))

    def reset(self, states: dict[str, np.ndarray]) -> None:
        """Start an episode: the history is filled with the first sample."""
        self._samples.clear()
        for _ in range(self._samples.maxlen or 1):
            self._samples.append(states)

    def push(self, states: dict[str, np.ndarray]) -> None:
        if not self._samples:
            self.reset(states)
        else:
            self._samples.append(states)

    def observation(self, phase: np.ndarray | None, layout: Layout | None = None) -> np.ndarray:
        layout = layout or self.layout
        needed = layout.history_length * layout.history_spacing + 1
        if needed > len(self._samples):
            raise ValueError(f"layout needs {needed} samples of history, {len(self._samples)} are kept")
        parts: list[np.ndarray] = []
        for offset in layout.history_offsets:
            sample = self._samples[-1 - offset]
            missing = [n for n in layout.states if n not in sample]
            if missing:
                raise KeyError(f"missing feedback states {missing}")
            parts.extend(np.asarray(sample[name], dtype=np.float64) for name in layout.states)
        if layout.phase:
            if phase is None:
                raise KeyError("layout needs the phase vector")
            parts.append(np.asarray(phase, dtype=np.float64))
        return np.concatenate(parts)
