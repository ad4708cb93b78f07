import numpy as np
import pytest
import torch
from a1_core.checkpoint import PolicyMetadata, save_policy
from a1_core.controller import PolicyController
from a1_core.convention import JOINT_LOWER, JOINT_UPPER
from a1_core.estimator import EstimatorConfig
from a1_core.layouts import Layout
from a1_core.network import GaussianActor
from a1_core.tasks import get_task


@pytest.fixture
def policy_folder(tmp_path):
    """A randomly initialised full-state trot policy, saved and loaded as shipped ones are."""
    torch.manual_seed(0)
    layout, task = Layout.named("full", phase=True), get_task("trot")
    actor = GaussianActor(layout.size)
    with torch.no_grad():
        for p in actor.parameters():
            p.normal_(0.0, 0.3)  # large enough that outputs reach the joint limits' clamp
    save_policy(tmp_path / "p", actor, PolicyMetadata(task.name, layout, task.action_bounds, EstimatorConfig()))
    return tmp_path / "p"


def test_numpy_forward_equals_the_torch_network(policy_folder):
    controller = PolicyController.load(policy_folder)
    rng = np.random.default_rng(0)
    for _ in range(20):
        obs = rng.normal(size=controller.layout.size)
        out = controller.act(obs)
        with torch.no_grad():
            raw = controller.actor.raw_output(torch.as_tensor(obs, dtype=torch.float32)[None])[0].double().numpy()
        np.testing.assert_allclose(out.network_output, raw, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(out.action, np.tanh(raw[:12]), atol=1e-5)
        assert np.all(out.joint_targets >= JOINT_LOWER) and np.all(out.joint_targets <= JOINT_UPPER)


def test_controller_keeps_its_own_copy_of_the_weights(policy_folder):
    controller = PolicyController.load(policy_folder)
    obs = np.zeros(controller.layout.size)
    before = controller.act(obs).network_output
    with torch.no_grad():
        for p in controller.actor.parameters():
            p.add_(1.0)
    np.testing.assert_array_equal(controller.act(obs).network_output, before)


def test_a_network_the_numpy_path_cannot_run_is_refused(policy_folder):
    actor = GaussianActor(4, (8,))
    actor.net[1] = torch.nn.Tanh()
    with pytest.raises(TypeError, match="Linear/ReLU"):
        PolicyController(actor, PolicyController.load(policy_folder).metadata)
