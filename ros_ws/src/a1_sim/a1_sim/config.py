"""Simulator settings: rates, gains, scenario and perturbations, all in SI units."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from a1_core.states import SENSOR_SIGMA

from a1_sim.terrain import TERRAINS

SCENARIOS = tuple(TERRAINS)  # a1_sim.terrain is the registry


@dataclass
class NoiseConfig:
    """Gaussian sensor-noise standard deviations (0 disables each); the defaults are the states' registered
    sensor noise (a1_core.states, the paper's), each applied to the raw signal the state is made from."""

    enabled: bool = False
    joint_position: float = SENSOR_SIGMA["joint_position"]  # rad
    gravity_vector: float = SENSOR_SIGMA["gravity_vector"]  # tilt noise (rad) on the IMU orientation
    base_linear_velocity: float = SENSOR_SIGMA["base_linear_velocity"]  # m/s on the odometry velocity
    base_angular_velocity: float = SENSOR_SIGMA["base_angular_velocity"]  # rad/s on the gyro


@dataclass
class BoxAttackConfig:
    """A box thrown at the body: `direction` is 'left', 'right' or 'above' (where it comes from)."""

    enabled: bool = False
    time: float = 2.0  # s after reset
    direction: str = "right"
    mass: float = 10.0  # kg
    speed: float = 11.0  # m/s
    distance: float = 1.0  # m from the base at launch
    size: float = 0.15  # m edge


# (setting, lowest value, whether the lowest itself is refused): rates, gains and limits a world can run with
_NUMBER_BOUNDS = (
    ("physics_rate_hz", 0.0, True),
    ("control_rate_hz", 0.0, True),
    ("kp", 0.0, False),
    ("kd", 0.0, False),
    ("kp_scale", 0.0, False),
    ("torque_limit", 0.0, True),
    ("target_filter_cutoff_hz", 0.0, True),
    ("mass_scale", 0.0, True),
    ("rubble_count", 0, False),
    ("rough_max_height", 0.0, False),
    ("settle_time", 0.0, False),
    ("lateral_friction", 0.0, False),
    ("imu_average_ticks", 1, False),
    ("solver_iterations", 1, False),
)


@dataclass
class SimConfig:
    """Everything that defines one simulated world. `from_dict` rejects unknown keys."""

    physics_rate_hz: float = 1000.0
    control_rate_hz: float = 25.0
    kp: float = 100.0
    kd: float = 5.0
    kp_scale: float = 1.0
    torque_limit: float = 33.5
    target_filter_cutoff_hz: float = 4.0  # low-pass on the desired joint positions
    mass_scale: float = 1.0
    scenario: str = "flat"
    rubble_area: tuple[float, float] = (0.8, 0.8)
    rubble_count: int = 200
    rough_max_height: float = 0.03
    settle_time: float = 0.05  # s of PD settling after a reset
    lateral_friction: float = 1.0
    imu_average_ticks: int = 2  # the accelerometer reports the mean over this many ticks (2 ms)
    solver_iterations: int = 10  # PyBullet's default is 50; 10 keeps contacts stable at 1 kHz
    seed: int = 0
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    box_attack: BoxAttackConfig = field(default_factory=BoxAttackConfig)

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario '{self.scenario}'; choose one of {', '.join(SCENARIOS)}")
        for name, low, strict in _NUMBER_BOUNDS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"simulator setting {name} is {value!r}, not a finite number")
            if value < low or (strict and value == low):
                raise ValueError(f"simulator setting {name} is {value!r}; it must be {'>' if strict else '>='} {low:g}")
        ratio = self.physics_rate_hz / self.control_rate_hz
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"physics rate {self.physics_rate_hz} Hz must be a whole multiple of the control rate "
                f"{self.control_rate_hz} Hz"
            )
        if self.box_attack.direction not in ("left", "right", "above"):
            raise ValueError(f"box attack direction '{self.box_attack.direction}' must be left, right or above")

    @property
    def ticks_per_control(self) -> int:
        return int(round(self.physics_rate_hz / self.control_rate_hz))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SimConfig:
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown simulator settings {sorted(unknown)}; known: {sorted(known)}")
        data = dict(data)
        if isinstance(data.get("noise"), dict):
            data["noise"] = NoiseConfig(**data["noise"])
        if isinstance(data.get("box_attack"), dict):
            data["box_attack"] = BoxAttackConfig(**data["box_attack"])
        if "rubble_area" in data:
            data["rubble_area"] = tuple(data["rubble_area"])
        return cls(**data)
