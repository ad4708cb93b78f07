"""Simulator settings: rates, gains, scenario and perturbations, all in SI units."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

from a1_core.settings import check_ranges, setting
from a1_core.states import SENSOR_SIGMA

from a1_sim.terrain import TERRAINS

SCENARIOS = tuple(TERRAINS)  # a1_sim.terrain is the registry


@dataclass
class NoiseConfig:
    """Gaussian sensor-noise standard deviations (0 disables each); the defaults are the states' registered
    sensor noise (a1_core.states, the paper's), each applied to the raw signal the state is made from."""

    enabled: bool = setting(False, "add Gaussian sensor noise (the noise scenario)")
    joint_position: float = setting(SENSOR_SIGMA["joint_position"], "joint angle noise std (rad)", 0.0, 1.0)
    gravity_vector: float = setting(SENSOR_SIGMA["gravity_vector"], "IMU orientation tilt noise std (rad)", 0.0, 1.0)
    base_linear_velocity: float = setting(
        SENSOR_SIGMA["base_linear_velocity"], "odometry velocity noise std (m/s)", 0.0, 10.0
    )
    base_angular_velocity: float = setting(SENSOR_SIGMA["base_angular_velocity"], "gyro noise std (rad/s)", 0.0, 10.0)


BOX_DIRECTIONS = ("left", "right", "above")


@dataclass
class BoxAttackConfig:
    """A box thrown at the body from `direction` (where it comes from)."""

    enabled: bool = setting(False, "throw a box at the body (the box scenarios)")
    time: float = setting(2.0, "when, in s after the reset", 0.0, 1e6)
    direction: str = setting("right", f"where it comes from: {', '.join(BOX_DIRECTIONS)}")
    mass: float = setting(10.0, "box mass (kg)", 0.0, 1000.0, above=True)
    speed: float = setting(11.0, "launch speed (m/s)", 0.0, 100.0)
    distance: float = setting(1.0, "distance from the base at launch (m)", 0.0, 100.0, above=True)
    size: float = setting(0.15, "box edge (m)", 0.0, 10.0, above=True)


@dataclass
class SimConfig:
    """Everything that defines one simulated world. `from_dict` rejects unknown keys; each number is refused
    outside its range, by name."""

    physics_rate_hz: float = setting(1000.0, "physics steps per second", 0.0, 1e5, above=True)
    control_rate_hz: float = setting(25.0, "control steps per second (divides the physics rate)", 0.0, 1e4, above=True)
    kp: float = setting(100.0, "joint PD stiffness (N m/rad)", 0.0, 1e4)
    kd: float = setting(5.0, "joint PD damping (N m s/rad)", 0.0, 1e3)
    kp_scale: float = setting(1.0, "factor on the stiffness (a robustness scenario)", 0.0, 100.0)
    torque_limit: float = setting(33.5, "motor torque limit (N m)", 0.0, 1e3, above=True)
    target_filter_cutoff_hz: float = setting(
        4.0, "low-pass cutoff on the desired joint positions (Hz)", 0.0, 1e4, above=True
    )
    mass_scale: float = setting(1.0, "factor on every link's mass", 0.0, 100.0, above=True)
    scenario: str = setting("flat", f"terrain or scenario: {', '.join(SCENARIOS)}")
    rubble_area: tuple[float, float] = setting((0.8, 0.8), "rubble field size along x and y (m)")
    rubble_count: int = setting(200, "rubble cubes", 0, 100_000)
    rough_max_height: float = setting(0.03, "rough terrain's highest bump (m)", 0.0, 1.0)
    settle_time: float = setting(0.05, "s of PD settling after a reset", 0.0, 60.0)
    lateral_friction: float = setting(1.0, "ground friction coefficient", 0.0, 100.0)
    imu_average_ticks: int = setting(2, "physics ticks the accelerometer averages over (2 ms)", 1, 1000)
    solver_iterations: int = setting(
        10, "PyBullet solver iterations (its default is 50; 10 keeps contacts stable at 1 kHz)", 1, 10_000
    )
    seed: int = setting(0, "seed of the world's randomness (terrain, noise, pushes)")
    noise: NoiseConfig = setting(description="sensor noise", default_factory=NoiseConfig)
    box_attack: BoxAttackConfig = setting(description="box attack", default_factory=BoxAttackConfig)

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario '{self.scenario}'; choose one of {', '.join(SCENARIOS)}")
        check_ranges(self, "simulator")
        ratio = self.physics_rate_hz / self.control_rate_hz
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"physics rate {self.physics_rate_hz} Hz must be a whole multiple of the control rate "
                f"{self.control_rate_hz} Hz"
            )
        if self.box_attack.direction not in BOX_DIRECTIONS:
            raise ValueError(
                f"box attack direction '{self.box_attack.direction}' must be one of {', '.join(BOX_DIRECTIONS)}"
            )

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
