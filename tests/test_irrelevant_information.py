"""The read-out measures of docs/irrelevant_information/ on problems with known answers."""

from __future__ import annotations

import numpy as np

from scripts.irrelevant_information import r2, ridge


def test_a_linear_map_is_read_out_exactly_and_noise_not_at_all():
    rng = np.random.default_rng(0)
    x, x_new = rng.normal(size=(2000, 5)), rng.normal(size=(500, 5))
    w = rng.normal(size=(5, 3))
    y, y_new = x @ w + 2.0, x_new @ w + 2.0
    assert r2(ridge(x, y, x_new), y_new, y.mean(0)) > 0.999
    noise, noise_new = rng.normal(size=(2000, 3)), rng.normal(size=(500, 3))  # unrelated to x
    assert abs(r2(ridge(x, noise, x_new), noise_new, noise.mean(0))) < 0.03


def test_r2_is_one_for_the_truth_and_zero_for_the_mean():
    y = np.arange(12.0).reshape(6, 2)
    assert r2(y, y, y.mean(0)) == 1.0
    assert r2(np.broadcast_to(y.mean(0), y.shape), y, y.mean(0)) == 0.0
