"""Lockstep parity: the node graph reproduces the non-ROS rollout step for step."""

import numpy as np
import pytest
from a1_core.controller import PolicyController
from a1_core.poses import InitialPose
from a1_sim.config import SimConfig
from a1_sim.rollout import rollout
from graph_helpers import LOCKSTEP_CONFIG, policy_steps, ros_env, stack_run, wobbly_policy

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("compose", [False, True], ids=["separate", "composed"])
def test_lockstep_graph_matches_non_ros_rollout(tmp_path, compose):
    """Also with the estimator and the policy node composed in one process (`--compose`)."""
    policy = wobbly_policy(tmp_path / "policy")
    bag = tmp_path / "bag"
    result = stack_run(
        ros_env(tmp_path),
        str(LOCKSTEP_CONFIG),
        "--policy",
        str(policy),
        "--duration",
        "10",
        "--record",
        str(bag),
        "--log-dir",
        str(tmp_path / "logs"),
        *(["--compose"] if compose else []),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert (tmp_path / "logs" / "a1_control.log").exists() == compose
    graph = policy_steps(bag)
    reference = rollout(PolicyController.load(policy), SimConfig(seed=0), InitialPose(), duration=10.0).arrays()
    n = len(reference["observation"])
    assert n == 250
    np.testing.assert_array_equal(graph["step"][:n], np.arange(n))
    np.testing.assert_allclose(graph["observation"][:n], reference["observation"], atol=1e-6, rtol=0)
    np.testing.assert_allclose(graph["action"][:n], reference["action"], atol=1e-6, rtol=0)
    np.testing.assert_allclose(graph["joint_targets"][:n], reference["joint_targets"], atol=1e-6, rtol=0)
    # a policy that moves: the comparison is not of constants
    assert np.ptp(reference["action"], axis=0).max() > 1e-3


def test_lockstep_parity_holds_for_a_policy_with_its_own_estimator_settings(tmp_path):
    """Normalised contact forces and a 1 Hz gait clock: a1-stack configures the estimator from the policy, and the
    graph still reproduces the rollout (which builds its estimator from the same checkpoint)."""
    from a1_core.estimator import EstimatorConfig

    trained = EstimatorConfig(contact_mode="normalized", gait_period=1.0)
    policy = wobbly_policy(tmp_path / "policy", estimator=trained)
    bag = tmp_path / "bag"
    result = stack_run(
        ros_env(tmp_path), str(LOCKSTEP_CONFIG), "--policy", str(policy), "--duration", "4", "--record", str(bag)
    )
    assert result.returncode == 0, result.stdout + result.stderr
    graph = policy_steps(bag)
    reference = rollout(PolicyController.load(policy), SimConfig(seed=0), InitialPose(), duration=4.0).arrays()
    n = len(reference["observation"])
    np.testing.assert_array_equal(graph["step"][:n], np.arange(n))
    np.testing.assert_allclose(graph["observation"][:n], reference["observation"], atol=1e-6, rtol=0)
    np.testing.assert_allclose(graph["action"][:n], reference["action"], atol=1e-6, rtol=0)
    phase = reference["observation"][:, -2:]  # sin, cos of the 1 s gait clock: a full turn in 25 steps
    np.testing.assert_allclose(phase[25], phase[0], atol=1e-9)
    assert not np.allclose(phase[12], phase[0])
