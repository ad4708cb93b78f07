"""First-order Butterworth low-pass: one definition for the PD target filter and the estimator."""

from __future__ import annotations

import math

import numpy as np


class ButterworthLowPass:
    """First-order Butterworth low-pass, discretised by the bilinear transform with pre-warping.

    Pre-warping puts the -3 dB point exactly at `cutoff_hz` for the given sample rate. The state
    is initialised to the first sample (`reset`), so a constant input passes through unchanged.
    """

    def __init__(self, cutoff_hz: float, sample_rate_hz: float, size: int) -> None:
        if not 0.0 < cutoff_hz < sample_rate_hz / 2.0:
            raise ValueError(
                f"cutoff {cutoff_hz} Hz must lie in (0, {sample_rate_hz / 2.0}) Hz "
                f"(below Nyquist of the {sample_rate_hz} Hz sample rate)"
            )
        self.cutoff_hz = cutoff_hz
        self.sample_rate_hz = sample_rate_hz
        k = math.tan(math.pi * cutoff_hz / sample_rate_hz)
        self.b = k / (1.0 + k)  # b0 == b1
        self.a = (k - 1.0) / (k + 1.0)  # y[n] = b (x[n] + x[n-1]) - a y[n-1]
        self.size = size
        self._x_prev = np.zeros(size)
        self._y_prev = np.zeros(size)
        self.initialised = False

    def reset(self, x0: np.ndarray) -> np.ndarray:
        """Set the state to a steady value `x0` and return it."""
        x0 = np.asarray(x0, dtype=np.float64)
        self._x_prev = x0.copy()
        self._y_prev = x0.copy()
        self.initialised = True
        return self._y_prev.copy()

    def step(self, x: np.ndarray) -> np.ndarray:
        """Filter one sample; the first sample after construction initialises the state."""
        x = np.asarray(x, dtype=np.float64)
        if not self.initialised:
            return self.reset(x)
        y = self.b * (x + self._x_prev) - self.a * self._y_prev
        self._x_prev = x
        self._y_prev = y
        return y

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(previous input, previous output), for loops that inline the difference equation."""
        return self._x_prev, self._y_prev

    def set_state(self, x_prev: np.ndarray, y_prev: np.ndarray) -> None:
        self._x_prev, self._y_prev = np.asarray(x_prev, dtype=np.float64), np.asarray(y_prev, dtype=np.float64)
        self.initialised = True

    def gain_at(self, frequency_hz: float) -> float:
        """Magnitude of the discrete frequency response at `frequency_hz` (for tests and docs)."""
        z = np.exp(1j * 2.0 * np.pi * frequency_hz / self.sample_rate_hz)
        h = self.b * (1.0 + 1.0 / z) / (1.0 + self.a / z)
        return float(abs(h))
