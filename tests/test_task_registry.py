"""A new skill is one entry in a1_core/tasks.py: with only that entry added, the command line offers it, its key
layout, reward, metrics and evaluation starts follow from it. Run in a subprocess on a patched copy of the module."""

from __future__ import annotations

from registry_probe import run_with_entry

ENTRY = 'TASKS["trot_fast"] = dataclasses.replace(TASKS["trot"], name="trot_fast", desired_velocity=0.8)\n'
CHECKS = """
from a1_core.layouts import Layout
from a1_saliency.metrics import GAIT_SPEED
from training.cli import build_parser, project_config
from training.env import A1LocomotionEnv

parser, _ = build_parser()
cfg = project_config(parser.parse_args(["train", "--task", "trot_fast", "--states", "key", "--out", "RUN"]))
assert cfg.layout.states == Layout.named("trot").states and cfg.phase
assert GAIT_SPEED["trot_fast"] == 0.8
env = A1LocomotionEnv("trot_fast", cfg.layout, init_mode="key", seed=0)
env.reset(seed=0)
_, reward, *_ = env.step(env.action_space.sample() * 0)
assert env.task.desired_velocity == 0.8
name, pose = env.task.evaluation_case(1, "test")
assert name == "test_1_key_pose_0"
env.close()
print("ok")
"""


def test_a_new_skill_is_one_entry_in_one_file():
    run_with_entry("a1_core.tasks", "TASK_NAMES: tuple[str, ...] = tuple(TASKS)", ENTRY, CHECKS)
