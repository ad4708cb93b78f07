"""The non-ROS path: simulator, estimator and policy in one loop, step for step like the graph.

Training evaluation, the parity test and the offline benchmark studies run policies through
here; the node graph must reproduce its observations and actions exactly (lockstep mode).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from a1_core.controller import PolicyController
from a1_core.estimator import FeedbackEstimator
from a1_core.poses import InitialPose
from a1_core.sensors import GroundTruth
from a1_core.tasks import fallen

from a1_sim.config import SimConfig
from a1_sim.simulator import A1Simulator


@dataclass
class RolloutRecord:
    """Per control step k: the observation the policy saw and what it did; truth after the step."""

    observations: list[np.ndarray] = field(default_factory=list)
    network_outputs: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    joint_targets: list[np.ndarray] = field(default_factory=list)
    joint_torques: list[np.ndarray] = field(default_factory=list)
    truths: list[GroundTruth] = field(default_factory=list)  # truths[0] is at reset, truths[k+1] after step k

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "observation": np.array(self.observations),
            "network_output": np.array(self.network_outputs),
            "action": np.array(self.actions),
            "joint_targets": np.array(self.joint_targets),
            "joint_torque": np.array(self.joint_torques),
        }


def rollout(
    controller: PolicyController,
    sim_config: SimConfig,
    pose: InitialPose | None = None,
    duration: float = 10.0,
    stop_on_fall: bool = False,
    open_loop_targets: np.ndarray | None = None,
) -> RolloutRecord:
    """Run one episode. `open_loop_targets` [n, 12] replays targets cyclically instead of acting."""
    sim = A1Simulator(sim_config)
    try:
        sim.reset(pose or InitialPose())
        estimator = FeedbackEstimator(controller.metadata.estimator, controller.layout)
        obs = estimator.reset(sim.read_sensors())
        record = RolloutRecord()
        record.truths.append(sim.ground_truth())
        steps = int(round(duration * sim_config.control_rate_hz))
        for k in range(steps):
            out = controller.act(obs)
            targets = out.joint_targets if open_loop_targets is None else open_loop_targets[k % len(open_loop_targets)]
            record.observations.append(obs)
            record.network_outputs.append(out.network_output)
            record.actions.append(out.action)
            record.joint_targets.append(np.asarray(targets, dtype=np.float64))
            samples = sim.step_sampled(targets, estimator.config.samples_per_control)
            record.joint_torques.append(samples[-1].joint_torque)
            obs = estimator.update(samples)
            truth = sim.ground_truth()
            record.truths.append(truth)
            if stop_on_fall and fallen(truth):
                break
        return record
    finally:
        sim.close()
