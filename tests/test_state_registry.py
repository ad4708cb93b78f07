"""A feedback state computed from existing sensors is one entry in a1_core/states.py: with only that entry added,
the layouts, the estimator, the training environment, the policy node's input check, saliency's groups and the
figures all know it. Run in a subprocess on a copy of the module with one extra entry."""

from __future__ import annotations

from a1_core.states import STATE_SIZE
from registry_probe import run_with_entry

ENTRY = (
    'FEEDBACK_STATES = (*FEEDBACK_STATES, FeedbackState("base_height", ("z",), "base height", "m", (-1.0, 10.0), '
    'lambda b: b.field("base_position")[:, 2:3], mirror=StateMirror((0,), (1.0,))))\n'
)
CHECKS = f"""
import numpy as np
from a1_core.layouts import Layout
from a1_core.states import STATE_NAMES, STATE_SIZE, implausible
from a1_saliency.figures import pretty
from a1_saliency.saliency import Groups
from training.env import A1LocomotionEnv

assert STATE_NAMES[-1] == "base_height" and STATE_SIZE == {STATE_SIZE} + 1
layout = Layout(("joint_position", "base_height"), True)
env = A1LocomotionEnv("trot", layout, init_mode="key", seed=0)
obs, info = env.reset(seed=0)
assert obs.shape == (12 + 1 + 2,)
height = float(obs[layout.entries[1].slice][0])
assert 0.2 < height < 0.4, height  # the robot's base height, filtered like every state
env.close()
assert implausible("base_height", np.array([0.3])) is None and "outside" in implausible("base_height", np.array([50.0]))
assert pretty("base_height") == "base height"
assert "base_height" in Groups.from_entries(list(layout.entries)).columns
assert "base_height" in Layout.named("irrelevant").states  # not a key state of any skill
print("ok")
"""


def test_a_new_feedback_state_is_one_entry_in_one_file():
    run_with_entry("a1_core.states", "STATES: dict[str, FeedbackState] = ", ENTRY, CHECKS)
