import numpy as np
import pytest
import torch
from a1_core.layouts import Layout
from a1_core.network import GaussianActor
from a1_saliency import saliency as sal
from a1_saliency.attribution import IntegratedGradients, actor_saliency_g, saliency_g
from a1_saliency.relu_ig import ReluMlpIntegratedGradients


def test_integrated_gradients_match_captum_in_float64():
    from captum.attr import IntegratedGradients as CaptumIG

    torch.manual_seed(0)
    actor = GaussianActor(20).double()
    x = torch.randn(40, 20, dtype=torch.float64)
    ours = saliency_g(actor.deterministic, x, n_steps=25, chunk_size=16)
    reference = torch.zeros_like(x)
    captum = CaptumIG(actor.deterministic)
    for j in range(12):
        reference += captum.attribute(
            x, baselines=torch.zeros_like(x), target=j, n_steps=25, method="riemann_right"
        ).abs()
    torch.testing.assert_close(ours, reference, atol=1e-5, rtol=0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_relu_mlp_shortcut_equals_autograd_and_captum(seed):
    """The exact shortcut against back-propagation at every path point, with switching units in both layers."""
    from captum.attr import IntegratedGradients as CaptumIG

    torch.manual_seed(seed)
    actor = GaussianActor(20, hidden=(64, 48)).double()
    for layer in actor.net:
        if isinstance(layer, torch.nn.Linear):
            torch.nn.init.normal_(layer.bias, std=0.5)  # many units switch along the path
    x = torch.randn(30, 20, dtype=torch.float64) * 2
    x[3] = 0.0  # a zero input: no path at all
    fast = ReluMlpIntegratedGradients.for_module(actor.net, actor.action_dim)
    assert fast is not None
    generic = saliency_g(actor.deterministic, x, n_steps=25, chunk_size=7)
    torch.testing.assert_close(fast.saliency_g(x, None, 25), generic, atol=1e-10, rtol=0)
    torch.testing.assert_close(actor_saliency_g(actor, x, 25, chunk_size=8), generic, atol=1e-10, rtol=0)
    baseline = torch.randn_like(x)
    reference = torch.zeros_like(x)
    captum = CaptumIG(actor.deterministic)
    for j in range(12):
        reference += captum.attribute(x, baselines=baseline, target=j, n_steps=11, method="riemann_right").abs()
    # captum builds its path coefficients in single precision, hence 1e-6 rather than rounding
    torch.testing.assert_close(fast.saliency_g(x, baseline, 11), reference, atol=1e-6, rtol=0)


def test_relu_mlp_shortcut_only_for_its_architecture():
    deep = GaussianActor(10, hidden=(16, 16, 16))
    assert ReluMlpIntegratedGradients.for_module(deep.net, 12) is None
    x = torch.randn(5, 10, dtype=torch.float64)
    deep = deep.double()
    torch.testing.assert_close(actor_saliency_g(deep, x, 25), saliency_g(deep.deterministic, x, 25))
    with pytest.raises(ValueError, match="generic"):
        actor_saliency_g(deep, x, 25, method="relu_mlp")


def test_integrated_gradients_of_a_linear_map_are_exact():
    weight = torch.randn(12, 5, dtype=torch.float64)
    x = torch.randn(7, 5, dtype=torch.float64)
    attributions = IntegratedGradients(lambda v: v @ weight.T).attribute(x, n_steps=25)
    # for a linear map, IG_j,i = W_ji * x_i exactly, whatever the number of steps
    torch.testing.assert_close(attributions, weight.unsqueeze(1) * x.unsqueeze(0))


def test_saliency_map_threshold_and_normalisation():
    g = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 8.0]])  # mean 3
    s = sal.saliency_map(g)
    np.testing.assert_allclose(s, [[0, 0, 0], [0, 0.2, 1.0]])


def test_importance_sums_to_one_and_ranks():
    layout = Layout(("joint_position", "gravity_vector"), phase=True)
    groups = sal.Groups.from_entries(list(layout.entries))
    s = np.zeros((10, layout.size))
    s[:, :12] = 0.5  # joint position: mean 0.5 per dim
    s[:, 12:15] = 1.0  # gravity: mean 1.0
    s[:, 15:] = 2.0  # phase
    rel = sal.importance(s, groups)
    assert set(rel) == {"joint_position", "gravity_vector"}
    assert rel["gravity_vector"] == pytest.approx(2 / 3) and sum(rel.values()) == pytest.approx(1.0)
    with_phase = sal.importance(s, groups, include_phase=True)
    assert with_phase["phase"] == pytest.approx(2 / 3.5)
    assert sal.key_states(rel, 0.6) == ["gravity_vector"]
    assert sal.key_states(rel, 0.8) == ["gravity_vector", "joint_position"]
    names, over_time = sal.importance_over_time(s, groups)
    np.testing.assert_allclose(over_time.sum(1), 1.0)
    mx = sal.importance(s, groups, variant="max")
    assert mx["gravity_vector"] == pytest.approx(2 / 3)


def test_history_shares_and_correlation():
    layout = Layout(("gravity_vector",), history_length=2, history_spacing=4)
    groups = sal.Groups.from_entries(list(layout.entries))
    s = np.zeros((5, 9))
    s[:, :3] = 1.0
    s[:, 3:6] = 0.5
    shares = sal.history_shares(s, groups)
    assert shares[0] == pytest.approx(2 / 3) and shares[2] == 0.0
    rng = np.random.default_rng(0)
    base = rng.normal(size=200)
    obs = np.stack([base, -base, rng.normal(size=200), np.ones(200), base, base, base, base, base], axis=1)
    corr, blocks = sal.correlation(obs, groups)
    assert corr[0, 1] == pytest.approx(1.0) and corr[0, 3] == 0.0 and corr[0, 2] < 0.3
    assert blocks.shape == (1, 1)


def test_sensing_accuracy_uses_state_range():
    layout = Layout(("joint_position", "joint_torque"))
    groups = sal.Groups.from_entries(list(layout.entries))
    obs = np.zeros((4, 24))
    obs[:, :12] = np.linspace(0, 2, 4)[:, None]  # range 2 rad
    m = sal.sensing_accuracy(obs, groups)
    np.testing.assert_allclose(m[:12], 0.01)
    np.testing.assert_allclose(m[12:], 0.0)  # no known sensor noise for torque


def test_phase_share_by_contact_reads_the_phase_from_the_observation():
    from a1_core.states import phase_vector

    layout = Layout(("joint_position",), phase=True)
    groups = sal.Groups.from_entries(list(layout.entries))
    steps = 48  # four trot cycles of 12 control steps, starting at an arbitrary phase
    obs = np.zeros((steps, layout.size))
    s = np.zeros_like(obs)
    phase_cols, joint_cols = groups.columns["phase"], groups.columns["joint_position"]
    for t in range(steps):
        k = t + 7
        obs[t, phase_cols] = phase_vector(k, 0.48, 25.0)
        phi = (k % 12) / 12
        s[t, phase_cols if 0.05 <= phi < 0.5 else joint_cols] = 1.0  # all saliency on the phase, or none
    shares = sal.phase_share_by_contact(s, obs, groups, "trot")
    # FL and RR stand in phi < 0.55 (7 of 12 steps, 5 of them phase-only) and swing after it (no phase);
    # FR and RL swing exactly in the phase-only steps and stand in the others
    assert shares["stance"] == pytest.approx((5 / 7 + 5 / 7) / 4)
    assert shares["swing"] == pytest.approx(0.5)


def test_the_phase_vector_sets_neither_the_floor_nor_the_scale_of_the_feedback_ranking():
    """G known by construction, the same in every step: gravity 1.0, base linear velocity 0.9, base angular
    velocity 0.1 (three dimensions each) and a large phase attribution 2.0 (two). Over the nine feedback
    dimensions the floor is 2/3, so S is 1/3, 7/30 and 0: r = 1/1.7 and 0.7/1.7, and both states are key at 80%.
    With the phase in the floor (10/11) base linear velocity falls below it and gravity alone is key."""
    from a1_core.layouts import Layout
    from a1_saliency.analysis import analyze_g

    layout = Layout(("gravity_vector", "base_linear_velocity", "base_angular_velocity"), phase=True)
    groups = sal.Groups.from_entries(list(layout.entries))
    values = {"gravity_vector": 1.0, "base_linear_velocity": 0.9, "base_angular_velocity": 0.1, "phase": 2.0}
    g = np.zeros((10, layout.size))
    for name, value in values.items():
        g[:, groups.columns[name]] = value
    result = analyze_g("synthetic", g, groups, np.random.default_rng(0).normal(size=(10, layout.size)), 0.8)
    assert result.relative["gravity_vector"] == pytest.approx(1 / 1.7)
    assert result.relative["base_linear_velocity"] == pytest.approx(0.7 / 1.7)
    assert result.key_states == ["gravity_vector", "base_linear_velocity"]
    # the other convention, the floor over every dimension (10/11): only gravity stays above it
    everywhere = sal.importance(sal.saliency_map(g), groups)
    assert everywhere["gravity_vector"] == pytest.approx(1.0) and everywhere["base_linear_velocity"] == 0.0
    assert sal.key_states(everywhere, 0.8) == ["gravity_vector"]
    # the phase share under both conventions: 4/3 of 4/3 + 1/3 + 7/30, and 12/11 of 12/11 + 1/11
    assert result.relative_with_phase["phase"] == pytest.approx((4 / 3) / (4 / 3 + 1 / 3 + 7 / 30))
    assert result.phase_share_all_dims_floor == pytest.approx(12 / 13)


def test_every_registered_state_has_its_own_figure_colour_and_the_first_ten_are_tab10():
    import matplotlib.pyplot as plt
    from a1_core.states import DISPLAY_NAMES
    from a1_saliency.figures import COLORS

    assert set(COLORS) == set(DISPLAY_NAMES)
    assert len(set(COLORS.values())) == len(COLORS)
    assert list(COLORS.values())[:10] == list(plt.get_cmap("tab10").colors)[: min(10, len(COLORS))]
