"""The feedback estimator fed by the simulator: its states, filters at the sensor rate, history and velocity
estimate (it lives in a1_core; these tests need simulated sensors, so they sit with a1_sim)."""

import dataclasses

import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.estimator import EstimatorConfig, FeedbackEstimator
from a1_core.layouts import Layout
from a1_core.observation import ObservationBuilder
from a1_core.poses import InitialPose
from a1_core.states import STATE_DIMS, ContactModel, phase_vector


def test_phase_vector_formula():
    np.testing.assert_allclose(phase_vector(0, 0.48, 25.0), [0.0, 1.0])
    np.testing.assert_allclose(phase_vector(3, 0.48, 25.0), [1.0, 0.0], atol=1e-12)  # a quarter of 12 steps
    np.testing.assert_allclose(phase_vector(12, 0.48, 25.0), phase_vector(0, 0.48, 25.0), atol=1e-12)


def test_contact_models():
    forces = np.array([[0, 0, 0.0], [0, 0, 2.0], [3.0, 0, 4.0], [0, 0, 500.0]])
    np.testing.assert_allclose(ContactModel("sigmoid")(forces), 1 / (1 + np.exp(-2 * (np.array([0, 2, 5, 500]) - 2))))
    normalized = ContactModel("normalized")(forces)
    assert normalized[0] == 0 and normalized[3] == 1.0
    assert normalized[2] == pytest.approx(5.0 / (12.458 * 9.81))


def test_states_while_standing(make_sim):
    sim = make_sim()
    sim.reset(InitialPose())
    est = FeedbackEstimator(EstimatorConfig(), Layout.named("full", phase=True))
    obs = est.reset(sim.read_sensors())
    assert obs.shape == (sum(STATE_DIMS.values()) + 2,)  # every state and the phase
    for _ in range(10):
        obs = est.update(sim.step_sampled(cv.NOMINAL_POSE, est.config.samples_per_control))
    s = est.states
    np.testing.assert_allclose(s["gravity_vector"], [0, 0, -1], atol=0.01)
    np.testing.assert_allclose(s["joint_position"], cv.NOMINAL_POSE, atol=0.05)
    np.testing.assert_allclose(s["base_linear_velocity"], 0.0, atol=0.02)
    assert np.all(s["foot_contact"] > 0.99)
    feet = s["foot_position"].reshape(4, 3)
    assert np.all(feet[:, 2] < -0.25) and np.all(feet[[0, 1], 0] > 0.1) and np.all(feet[[0, 2], 1] > 0.05)
    assert est.step_count == 10
    np.testing.assert_allclose(obs[-2:], phase_vector(10, 0.48, 25.0))
    layout = Layout.named("trot", phase=True)
    builder = ObservationBuilder(layout)
    builder.reset(s)
    np.testing.assert_array_equal(est.observation(layout), builder.observation(est.phase()))


def _shifted(raw, offset: float):
    return dataclasses.replace(raw, joint_position=raw.joint_position + offset)


def test_filter_starts_at_first_sample_and_follows_a_step_sample_by_sample(make_sim):
    """The filter runs at the sensor rate: a step that arrives halfway through a control period shows as
    the 500 Hz filter's response to 10 samples, which a filter run once per control step cannot tell."""
    sim = make_sim()
    sim.reset(InitialPose())
    est = FeedbackEstimator(EstimatorConfig())
    assert est.config.filter_rate_hz == 500.0 and est.config.samples_per_control == 20
    raw = sim.read_sensors()
    est.reset(raw)
    np.testing.assert_array_equal(est.states["joint_position"], raw.joint_position)
    samples = [_shifted(raw, 0.0 if i < 10 else 1.0) for i in range(20)]
    est.update(samples)
    response = est.states["joint_position"] - raw.joint_position
    k = np.tan(np.pi * 10.0 / 500.0)
    b, a = k / (1 + k), (k - 1) / (k + 1)
    expected, previous = 0.0, 0.0
    for _ in range(10):  # the discrete first-order step response over the 10 samples since the step
        expected, previous = b * (1.0 + previous) - a * expected, 1.0
    np.testing.assert_allclose(response, expected, rtol=1e-9)
    assert expected == pytest.approx(1 - np.exp(-2 * np.pi * 10.0 * 0.02), abs=0.03)  # the continuous 10 Hz lag
    late = FeedbackEstimator(EstimatorConfig())
    late.reset(raw)
    late.update([_shifted(raw, 0.0 if i < 15 else 1.0) for i in range(20)])
    assert (late.states["joint_position"] - raw.joint_position < response - 0.1).all()  # when the step came matters


@pytest.mark.parametrize("frequency", [10.0, 12.0])
def test_state_filter_has_the_gain_of_a_10_hz_filter_run_at_500_hz(make_sim, frequency):
    """Measured through the estimator at the control instants: a sine on the joint positions, sampled at
    500 Hz, comes out with the gain of the first-order filter run at 500 Hz: -3 dB at 10 Hz, -3.88 dB at 12 Hz.
    The 10 Hz point alone cannot tell the rates apart (a bilinear filter is warped to its cutoff at any rate);
    at 12 Hz the filter run once per 25 Hz control step gives about -14 dB."""
    sim = make_sim()
    sim.reset(InitialPose())
    est = FeedbackEstimator(EstimatorConfig())
    assert est.config.filter_rate_hz == 500.0
    raw = sim.read_sensors()
    est.reset(_shifted(raw, 0.0))
    out = []
    for k in range(400):
        t = (k * 20 + np.arange(1, 21)) / 500.0
        est.update([_shifted(raw, np.sin(2 * np.pi * frequency * ti)) for ti in t])
        out.append(est.states["joint_position"][0] - raw.joint_position[0])
    tail = np.array(out[200:])
    amplitude = np.sqrt(2 * np.mean(tail**2))
    warped = np.tan(np.pi * frequency / 500.0) / np.tan(np.pi * 10.0 / 500.0)
    expected_db = -10 * np.log10(1 + warped**2)
    assert 20 * np.log10(amplitude) == pytest.approx(expected_db, abs=0.1)


def test_history_holds_past_samples(make_sim):
    sim = make_sim()
    sim.reset(InitialPose())
    layout = Layout.named("recovery", history_length=2, history_spacing=4)
    est = FeedbackEstimator(EstimatorConfig(), layout)
    est.reset(sim.read_sensors())
    seen = []
    for _ in range(12):
        obs = est.update(sim.step_sampled(cv.NOMINAL_POSE + 0.2, est.config.samples_per_control))
        seen.append(est.states["joint_position"].copy())
    np.testing.assert_array_equal(obs[layout.slice_of("joint_position", 1)], seen[-5])
    np.testing.assert_array_equal(obs[layout.slice_of("joint_position", 2)], seen[-9])


def test_velocity_estimate_tracks_ground_truth_after_a_push(make_sim):
    # a push the robot survives on its feet (a 3 kg box at 4 m/s), where leg odometry holds
    sim = make_sim(box_attack={"enabled": True, "time": 0.2, "direction": "right", "mass": 3.0, "speed": 4.0})
    sim.reset(InitialPose())
    est = FeedbackEstimator(EstimatorConfig(velocity_source="estimated"))
    est.reset(sim.read_sensors())
    errors, speeds = [], []
    for _ in range(40):
        est.update(sim.step_sampled(cv.NOMINAL_POSE, est.config.samples_per_control))
        truth = sim.ground_truth().base_linear_velocity
        errors.append(np.linalg.norm(est.last_velocity_world - truth))
        speeds.append(np.linalg.norm(truth))
    assert max(speeds) > 0.3
    assert np.median(errors) < 0.1


def test_bad_config():
    with pytest.raises(ValueError, match="velocity_source"):
        EstimatorConfig(velocity_source="gps")
    with pytest.raises(ValueError, match="unknown estimator settings"):
        EstimatorConfig.from_dict({"cutof_hz": 3})
    with pytest.raises(ValueError, match="Nyquist"):
        EstimatorConfig(filter_rate_hz=25.0, cutoff_hz=12.5)
    with pytest.raises(ValueError, match="whole multiple"):
        EstimatorConfig(filter_rate_hz=60.0)


def test_policies_saved_with_the_filter_at_the_control_rate_keep_it():
    legacy = EstimatorConfig.from_dict({"rate_hz": 25.0, "cutoff_hz": 10.0})
    assert legacy.filter_rate_hz == 25.0 and legacy.samples_per_control == 1


@pytest.mark.parametrize("velocity_source", ["odometry", "estimated"])
def test_samples_filtered_ahead_of_the_control_instant_give_the_same_states(make_sim, velocity_source):
    """What a realtime estimator does (a period's samples through the filters as they come, the instant's at
    the instant) gives the observation of one update over the period, bit for bit."""
    sim = make_sim()
    sim.reset(InitialPose())
    config = EstimatorConfig(velocity_source=velocity_source)
    whole, ahead = FeedbackEstimator(config), FeedbackEstimator(config)
    first = sim.read_sensors()
    whole.reset(first)
    ahead.reset(first)
    sim.set_target(cv.leg_pose(*((0.1, -0.6, 1.3),) * 4))
    for _ in range(3):
        period = []
        for _ in range(config.samples_per_control):
            sim.advance(sim.config.ticks_per_control // config.samples_per_control)
            period.append(sim.read_sensors())
        expected = whole.update(period)
        for raw in period[:-1]:
            ahead.prefilter([raw])
        np.testing.assert_array_equal(ahead.update(period[-1:]), expected)  # bit-identical
        for name, value in whole.states.items():
            np.testing.assert_array_equal(ahead.states[name], value)
