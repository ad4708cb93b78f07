"""The sim node's parameters, declared here without the simulator, so that a launcher can check a
parameter file against them before anything starts (importing the node would load pybullet)."""

from __future__ import annotations

from a1_core.contact import ContactModel
from a1_core.poses import InitialPose
from a1_ros.node_params import PEER_PARAMETERS, Param, dataclass_params

from a1_sim.config import SimConfig

MODES = ("lockstep", "realtime")
PARAMETERS = {  # the node's own parameters (the simulator's are "sim.*", the start pose's "initial_pose.*")
    "mode": Param("lockstep", "lockstep (advance only when the targets of the last control step came) or realtime"),
    "publish_rate_hz": Param(500.0, "sensor sample rate (Hz): divides the physics rate", low=1.0, high=1000.0),
    "truth_rate_hz": Param(
        0.0, "ground-truth rate (Hz) between control and publish rate; 0: the publish rate", low=0.0, high=1000.0
    ),
    "duration": Param(
        0.0, "simulated seconds before the node exits (0: until stopped; realtime only)", low=0.0, high=1e9
    ),
    "resend_period": Param(
        0.2, "lockstep: wall seconds without an answer before the samples are sent again", low=0.01, high=60.0
    ),
    "contact_c1": Param(
        ContactModel.c1, "foot-contact sigmoid steepness (1/N) on /a1/foot_contacts", low=0.0, high=1000.0
    ),
    "contact_c2": Param(ContactModel.c2, "foot-contact sigmoid threshold (N) on /a1/foot_contacts", low=0.0, high=1e4),
    "wait_for_subscribers": Param(0, "wait for this many control subscribers before the first sample", low=0, high=100),
    "wait_for_recorder": Param(False, "also wait until a recorder subscribes to the policy steps"),
    "wait_for_saliency": Param(
        False, "also wait until a live saliency node takes the policy steps and offers a1/saliency"
    ),
    "wait_timeout": Param(10.0, "seconds to wait for them before starting anyway", low=0.0, high=3600.0),
    **PEER_PARAMETERS,
}
INITIAL_POSE_PARAMETERS = {  # the start pose a parameter file may set (x and y stay at the origin)
    name: param
    for name, param in dataclass_params(InitialPose(), "read at start").items()
    if name in ("height", "roll", "pitch", "yaw", "joints")
}


SIM_PARAMETERS = dataclass_params(SimConfig(), "simulator setting, a1_sim/config.py; read at start")


def known_parameters() -> set[str]:
    """Every parameter name the sim node declares (nested names joined with '.')."""
    sim = {"sim." + k for k in SIM_PARAMETERS}
    return set(PARAMETERS) | sim | {"initial_pose." + k for k in INITIAL_POSE_PARAMETERS}
