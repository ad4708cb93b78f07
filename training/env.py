"""Gymnasium environment of one locomotion skill on the shared simulator and estimator cores.

Observation: the chosen layout from the estimator core (exactly what the policy node builds).
Action: 12 values in [-1, 1] mapped linearly onto the task's joint-target bounds. One step is one
25 Hz control period over the 1 kHz PD loop, with the sensors read and filtered at the estimator's
filter rate in it; episodes last 10 s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from a1_core.actions import ActionBounds
from a1_core.estimator import EstimatorConfig, FeedbackEstimator
from a1_core.layouts import Layout
from a1_core.poses import InitialPose
from a1_core.rotations import yaw_of
from a1_core.tasks import TaskSpec, fallen, get_task
from a1_sim.config import SimConfig
from a1_sim.simulator import A1Simulator
from a1_sim.terrain import TERRAINS

from training.rewards import REWARDS, StepContext, heading_velocity

if TYPE_CHECKING:
    from training.config import RunConfig


VELOCITY_FRAMES = ("heading", "initial")  # the velocity term in the current heading, or the episode's first


class A1LocomotionEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(
        self,
        task: str | TaskSpec,
        layout: Layout,
        sim_config: SimConfig | None = None,
        estimator_config: EstimatorConfig | None = None,
        episode_seconds: float = 10.0,
        init_mode: str = "mixed",
        seed: int = 0,
        velocity_frame: str = "heading",
        reward: str = "project",
        action_bounds: ActionBounds | None = None,
        reject_self_intersecting: bool = True,
        velocity_sigma: float | None = None,
    ) -> None:
        """`velocity_frame`: the velocity term measures the base velocity in the current heading
        ("heading") or in the episode's initial heading ("initial"). `reward`: "project" or "paper"
        (training/rewards.py). `action_bounds`: the action mapping (default: the task's bounds).
        `reject_self_intersecting`: draw random start poses again while a leg lies inside the body
        (18-25% of the random poses do; off only for runs started before the check existed).
        `velocity_sigma`: the paper reward's gait velocity scale (None: the authors' 0.25 m/s)."""
        if velocity_frame not in VELOCITY_FRAMES:
            raise ValueError(f"velocity_frame {velocity_frame!r} is not one of {', '.join(VELOCITY_FRAMES)}")
        self.velocity_frame = velocity_frame
        self._reference_yaw: float | None = None
        self.task = get_task(task) if isinstance(task, str) else task
        self.layout = layout
        self.sim_config = sim_config or SimConfig(seed=seed)
        self.estimator_config = estimator_config or EstimatorConfig(control_rate_hz=self.sim_config.control_rate_hz)
        if abs(self.estimator_config.control_rate_hz - self.sim_config.control_rate_hz) > 1e-9:
            raise ValueError("estimator and simulator control rates differ")
        self.sim = A1Simulator(self.sim_config)
        self.estimator = FeedbackEstimator(self.estimator_config, layout)
        self.bounds = action_bounds or self.task.action_bounds
        if reward not in REWARDS:
            raise ValueError(f"reward {reward!r} is not one of {', '.join(REWARDS)}")
        self.reward_kind = reward
        self.velocity_sigma = velocity_sigma
        self.reject_self_intersecting = reject_self_intersecting
        self.max_steps = int(round(episode_seconds * self.sim_config.control_rate_hz))
        self.init_mode = init_mode
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (layout.size,), np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (12,), np.float64)
        self._rng = np.random.default_rng(seed)
        self.steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        pose = (options or {}).get("pose")
        if not isinstance(pose, InitialPose):
            pose = self._draw_pose((options or {}).get("init_mode", self.init_mode))
        self.sim.reset(pose, rebuild_world=TERRAINS[self.sim_config.scenario].loose)
        obs = self.estimator.reset(self.sim.read_sensors())
        self.steps = 0
        if self.velocity_frame == "initial":
            self._reference_yaw = yaw_of(self.sim.ground_truth().base_orientation)
        return obs, self._info()

    def _draw_pose(self, mode: str, attempts: int = 100) -> InitialPose:
        """A start pose of the task's initialisation, drawn again while the robot would intersect itself."""
        if not self.reject_self_intersecting:
            return self.task.initial_pose(self._rng, mode)
        return self.sim.draw_clear_pose(lambda: self.task.initial_pose(self._rng, mode), attempts)

    def _info(self) -> dict[str, Any]:
        return {"joint_position": self.estimator.states["joint_position"].copy(), "step": self.steps}

    def step(self, action: np.ndarray):
        targets = self.bounds.to_joint_targets(action)
        samples = self.sim.step_sampled(targets, self.estimator_config.samples_per_control)
        raw = samples[-1]
        truth = self.sim.ground_truth()
        obs = self.estimator.update(samples)
        self.steps += 1
        ctx = StepContext(
            raw,
            truth,
            truth.foot_velocities,
            self.estimator.step_count,
            self.estimator_config.gait_period,
            self.estimator_config.control_rate_hz,
            self._reference_yaw,
        )
        reward, terms = REWARDS[self.reward_kind](self.task, ctx, self.velocity_sigma)
        terminated = bool(self.task.terminate_early and fallen(truth))
        truncated = self.steps >= self.max_steps
        info = self._info()
        info["terms"] = terms
        info["joint_targets"] = targets
        info["truth"] = truth
        info["velocity"] = heading_velocity(truth, self._reference_yaw)  # the velocity term's, for relabelling
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self.sim.close()


def make_env(cfg: RunConfig, seed: int) -> A1LocomotionEnv:
    """The environment a training run steps: its task, layout, scenario, contact mode and gait period."""
    if cfg.init_mode is None:  # RunConfig.__post_init__ resolves it
        raise ValueError("the run's init_mode is unresolved")
    return A1LocomotionEnv(
        cfg.task,
        cfg.env_layout,  # the critics' inputs, the actor's among them (RunConfig.actor_positions)
        SimConfig(scenario=cfg.scenario, seed=seed),
        EstimatorConfig(contact_mode=cfg.contact_mode, gait_period=cfg.gait_period),
        init_mode=cfg.init_mode,
        seed=seed,
        velocity_frame=cfg.velocity_frame,
        reward=cfg.reward,
        action_bounds=cfg.action_bounds,
        reject_self_intersecting=cfg.reject_self_intersecting,
        velocity_sigma=cfg.velocity_sigma,
    )
