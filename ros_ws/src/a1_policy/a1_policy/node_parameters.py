"""The deployment nodes' parameters, without ROS or torch imports: a1-stack checks a parameter file against them
before any process starts (in a fraction of a second), and each node declares its own table from here."""

from __future__ import annotations

from a1_core.estimator import EstimatorConfig
from a1_ros.node_params import PEER_PARAMETERS, Param, dataclass_params
from a1_saliency.saliency import PATH_POINTS

# the longest a node's first output waits for a recorder (or the live saliency node) to match; then it runs anyway,
# with a warning
RECORDER_WAIT_S = 60.0

POLICY_PARAMETERS = {
    "policy": Param("", "policy folder (policy.json + policy.safetensors) to run"),
    "stale_periods": Param(
        3.0,
        "hold when no good input came for this many control periods (changes take effect at once)",
        read_only=False,
        low=0.5,
        high=1000.0,
    ),
    "feedback_states": Param([""], "the checkpoint's input states, as a check (empty: take them from the policy)"),
    "check_estimator": Param(True, "act only once the estimator's latched settings agree with the checkpoint"),
    "wait_for_recorder": Param(
        False,
        "lockstep recording: answer the first step only once a recorder takes this node's policy steps and targets "
        "(a1-stack sets it with --record), so the bag starts at step 0",
    ),
    "wait_for_saliency": Param(
        False,
        "lockstep live saliency: answer the first step only once the saliency node takes this node's policy steps "
        "too (a1-stack sets it with --live-saliency), so its importance starts at step 0",
    ),
    **PEER_PARAMETERS,
}

# besides the estimator settings (EstimatorConfig, which the policy's checkpoint owns)
ESTIMATOR_PARAMETERS = {
    "sample_tolerance": Param(
        0.0005, "how early (s) a stamp may be and still count as the sample due", low=0.0, high=0.1
    ),
    "odom_max_age": Param(
        0.1, "the latest odometry up to this old (s) stands in for a sample's own", low=0.0, high=10.0
    ),
    "wait_for_recorder": Param(
        False,
        "recording: send a step's states only once a recorder takes every per-state feedback topic (a1-stack sets "
        "it with --record; lockstep re-sends the sample meanwhile), so the bag's per-state topics start at step 0",
    ),
    "recorder_node": PEER_PARAMETERS["recorder_node"],
}


# the estimator settings each policy was trained with: the launcher sets them from the checkpoint
TRAINED_SETTINGS = dataclass_params(
    EstimatorConfig(), "owned by the policy's checkpoint; a1-stack sets it; read at start"
)


def estimator_parameters() -> set[str]:
    """The estimator node's parameter names: the checkpoint-owned settings and its own."""
    return set(TRAINED_SETTINGS) | set(ESTIMATOR_PARAMETERS)


SALIENCY_PARAMETERS = {
    "policy": Param("", "the policy folder the policy node runs (the same weights)"),
    "steps": Param(PATH_POINTS, "integrated-gradients path points", low=1, high=1000),
    "wait_for_recorder": Param(
        False,
        "recording: take policy steps only once a recorder takes a1/saliency (a1-stack sets it with --record); a "
        "policy that waits for this node then starts only when the importance of its first step reaches the bag",
    ),
    "recorder_node": PEER_PARAMETERS["recorder_node"],
}
