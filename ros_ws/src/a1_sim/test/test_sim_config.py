"""Simulator settings a world cannot run with are refused when read, each naming the setting (a control rate of
0 was a ZeroDivisionError in the launcher, a physics rate of 0 crashed the node, a negative gain was accepted)."""

from __future__ import annotations

import pytest
from a1_sim.config import SimConfig


@pytest.mark.parametrize(
    ("setting", "value"),
    [
        ("control_rate_hz", 0),
        ("physics_rate_hz", 0.0),
        ("physics_rate_hz", float("nan")),
        ("kp", -1.0),
        ("torque_limit", 0.0),
        ("imu_average_ticks", 0),
        ("mass_scale", "heavy"),
    ],
)
def test_a_setting_no_world_runs_with_is_refused_by_name(setting, value):
    with pytest.raises(ValueError, match=setting):
        SimConfig.from_dict({setting: value})


def test_the_defaults_and_the_stack_files_settings_pass():
    SimConfig()
    SimConfig.from_dict({"control_rate_hz": 25.0, "physics_rate_hz": 1000.0, "kp": 0.0, "rubble_count": 0})
