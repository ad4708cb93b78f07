"""The sim node's parameters, declared here without the simulator, so that a launcher can check a
parameter file against them before anything starts (importing the node would load pybullet)."""

from __future__ import annotations

from a1_core import convention as cv
from a1_core.contact import ContactModel
from a1_ros import ros_io
from a1_ros.node_params import Param

from a1_sim.config import SimConfig

MODES = ("lockstep", "realtime")
PARAMETERS = {  # the node's own parameters (the simulator's are "sim.*", the start pose's "initial_pose.*")
    "mode": Param("lockstep", "lockstep (advance only when the targets of the last control step came) or realtime"),
    "publish_rate_hz": Param(500.0, "sensor sample rate (Hz): divides the physics rate", low=1.0, high=1000.0),
    "truth_rate_hz": Param(0.0, "ground-truth rate (Hz) between control and publish rate; 0: the publish rate"),
    "duration": Param(
        0.0, "simulated seconds before the node exits (0: until stopped; realtime only)", low=0.0, high=1e9
    ),
    "resend_period": Param(
        0.2, "lockstep: wall seconds without an answer before the samples are sent again", low=0.01, high=60.0
    ),
    "contact_c1": Param(ContactModel.c1, "foot-contact sigmoid steepness on /a1/foot_contacts"),
    "contact_c2": Param(ContactModel.c2, "foot-contact sigmoid threshold (N) on /a1/foot_contacts"),
    "wait_for_subscribers": Param(0, "wait for this many control subscribers before the first sample", low=0, high=100),
    "wait_for_recorder": Param(False, "also wait until a recorder subscribes to the policy steps"),
    "wait_timeout": Param(10.0, "seconds to wait for them before starting anyway", low=0.0, high=3600.0),
}
INITIAL_POSE_PARAMETERS = {
    "height": Param(cv.NOMINAL_HEIGHT, "start height of the base (m)"),
    "roll": Param(0.0, "start roll (rad)"),
    "pitch": Param(0.0, "start pitch (rad)"),
    "yaw": Param(0.0, "start yaw (rad)"),
    "joints": Param(cv.NOMINAL_POSE.tolist(), "start joint angles (rad, canonical order)"),
}


def known_parameters() -> set[str]:
    """Every parameter name the sim node declares (nested names joined with '.')."""
    sim = {"sim." + k for k in ros_io.flatten_dataclass(SimConfig())}
    return set(PARAMETERS) | sim | {"initial_pose." + k for k in INITIAL_POSE_PARAMETERS}
