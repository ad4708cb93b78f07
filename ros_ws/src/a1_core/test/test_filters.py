import numpy as np
import pytest
from a1_core.filters import ButterworthLowPass


@pytest.mark.parametrize(("cutoff", "rate"), [(4.0, 1000.0), (10.0, 25.0), (10.0, 500.0)])
def test_minus_3db_at_cutoff(cutoff, rate):
    filt = ButterworthLowPass(cutoff, rate, 1)
    assert filt.gain_at(cutoff) == pytest.approx(1 / np.sqrt(2), rel=1e-9)
    assert filt.gain_at(0.0) == pytest.approx(1.0)
    # measured on a long sine, not only from the formula: steady-state amplitude at the cutoff
    n = int(rate * 40 / cutoff)
    t = np.arange(n) / rate
    x = np.sin(2 * np.pi * cutoff * t)
    filt.reset(np.zeros(1))
    y = np.array([filt.step(np.array([v]))[0] for v in x])
    tail = y[n // 2 :]
    amplitude = np.sqrt(2 * np.mean(tail**2))
    assert 20 * np.log10(amplitude) == pytest.approx(-3.0103, abs=0.05)


def test_initialised_to_first_sample_passes_constants():
    filt = ButterworthLowPass(10.0, 25.0, 3)
    x = np.array([1.0, -2.0, 0.5])
    np.testing.assert_array_equal(filt.step(x), x)
    for _ in range(5):
        np.testing.assert_allclose(filt.step(x), x)


def test_rejects_cutoff_above_nyquist():
    with pytest.raises(ValueError, match="Nyquist"):
        ButterworthLowPass(20.0, 25.0, 1)


@pytest.mark.parametrize("setting", ["gait_period", "control_rate_hz", "filter_rate_hz", "cutoff_hz"])
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_an_estimator_setting_that_is_not_a_positive_number_is_refused_by_name(setting, value):
    """A gait period of 0 was accepted and divided by zero in the first callback."""
    from a1_core.estimator import EstimatorConfig

    with pytest.raises(ValueError, match=setting):
        EstimatorConfig.from_dict({setting: value})
