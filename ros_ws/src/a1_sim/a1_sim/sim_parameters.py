"""The sim node's parameters, declared here without the simulator, so that a launcher can check a
parameter file against them before anything starts (importing the node would load pybullet)."""

from __future__ import annotations

from a1_sim import convention as cv
from a1_sim import ros_io
from a1_sim.config import SimConfig

MODES = ("lockstep", "realtime")
PARAMETERS = {  # the node's own parameters (the simulator's are "sim.*", the start pose's "initial_pose.*")
    "mode": "lockstep",
    "publish_rate_hz": 500.0,
    "truth_rate_hz": 0.0,
    "duration": 0.0,
    "resend_period": 0.2,
    "contact_c1": 2.0,
    "contact_c2": 2.0,
    "wait_for_subscribers": 0,
    "wait_for_recorder": False,
    "wait_timeout": 10.0,
}
INITIAL_POSE_PARAMETERS = {
    "height": cv.NOMINAL_HEIGHT,
    "roll": 0.0,
    "pitch": 0.0,
    "yaw": 0.0,
    "joints": cv.NOMINAL_POSE.tolist(),
}


def known_parameters() -> set[str]:
    """Every parameter name the sim node declares (nested names joined with '.')."""
    sim = {"sim." + k for k in ros_io.flatten_dataclass(SimConfig())}
    return set(PARAMETERS) | sim | {"initial_pose." + k for k in INITIAL_POSE_PARAMETERS}
