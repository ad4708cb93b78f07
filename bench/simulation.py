"""Simulator speed: the PD loop alone, and the training environment against a bare PD loop."""

from __future__ import annotations

import time

import numpy as np
import pybullet
from a1_core import convention as cv
from a1_core.layouts import Layout
from a1_sim.simulator import A1Simulator


def pd_loop(seconds: float = 10.0) -> dict:
    """Simulated seconds per wall second of the 1 kHz PD loop holding the nominal stand."""
    sim = A1Simulator()
    sim.reset()
    sim.set_target(cv.NOMINAL_POSE)
    ticks = int(seconds * sim.config.physics_rate_hz)
    start = time.perf_counter()
    sim.advance(ticks)
    wall = time.perf_counter() - start
    sim.close()
    return {"simulated_s": seconds, "wall_s": round(wall, 3), "sim_s_per_wall_s": round(seconds / wall, 2)}


def _bare_loop(steps: int) -> float:
    """getJointStates, PD, setJointMotorControlArray, stepSimulation: the baseline the issue names."""
    sim = A1Simulator()
    sim.reset()
    cid, robot, ids = sim._client._client, sim.robot, sim._urdf_joint_ids
    target = cv.to_urdf(cv.NOMINAL_POSE)
    start = time.perf_counter()
    for _ in range(steps * sim.config.ticks_per_control):
        states = pybullet.getJointStates(robot, ids, physicsClientId=cid)
        q = np.array([s[0] for s in states])
        dq = np.array([s[1] for s in states])
        tau = np.minimum(np.maximum(100.0 * (target - q) - 5.0 * dq, -33.5), 33.5)
        pybullet.setJointMotorControlArray(robot, ids, pybullet.TORQUE_CONTROL, forces=tau, physicsClientId=cid)
        pybullet.stepSimulation(physicsClientId=cid)
    wall = time.perf_counter() - start
    sim.close()
    return steps / wall


def _env_loop(steps: int, filter_rate_hz: float = 500.0) -> float:
    from a1_core.estimator import EstimatorConfig

    from training.env import A1LocomotionEnv

    estimator = EstimatorConfig(filter_rate_hz=filter_rate_hz)
    env = A1LocomotionEnv("trot", Layout.named("full", phase=True), estimator_config=estimator, init_mode="key")
    env.reset(seed=0)
    action = env.bounds.to_action(cv.NOMINAL_POSE)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    wall = time.perf_counter() - start
    env.close()
    return steps / wall


def env_vs_bare(steps: int = 500, repeats: int = 3) -> dict:
    """Environment steps per second (full PD loop, sensors, estimator, rewards) over the bare loop's: with
    the state filters at the sensor rate (500 Hz, 20 sensor reads per step: the default), and once per
    control step (25 Hz, how policies were trained before)."""
    bare, env, env_25 = [], [], []
    for _ in range(repeats):  # interleaved, so load changes hit all three
        bare.append(_bare_loop(steps))
        env.append(_env_loop(steps))
        env_25.append(_env_loop(steps, filter_rate_hz=25.0))
    b, e, e25 = float(np.median(bare)), float(np.median(env)), float(np.median(env_25))
    return {
        "bare_steps_per_s": round(b, 1),
        "env_steps_per_s": round(e, 1),
        "ratio": round(e / b, 3),
        "env_filter_25hz_steps_per_s": round(e25, 1),
        "ratio_filter_25hz": round(e25 / b, 3),
        "goal_ratio": 0.8,
    }
