"""The five locomotion skills, one `TaskSpec` entry each in `TASKS`: contact schedule, key states, key poses,
target speed and height, swing height, one-sided terms, action bounds, discount and initialisation.

Shared by training (rewards, initialisation), the node graph (action bounds via checkpoints) and the offline
tools (reference contacts for swing/stance analysis, metric targets); every command line's task choices come
from `TASKS`. A new skill is one entry here (and its key-pose function beside it); a new kind of skill is one
`TASK_KINDS` entry here and one in each per-kind table (see `TaskKind`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar, cast

import numpy as np

from a1_core import convention as cv
from a1_core.actions import ActionBounds
from a1_core.poses import InitialPose
from a1_core.rotations import quat_to_matrix
from a1_core.sensors import GroundTruth

N = (0.0, -0.785, 1.57)  # nominal leg: hip roll, hip pitch, knee (rad)
FL, FR, RL, RR = 0, 1, 2, 3
_DEG = np.pi / 180.0
T = TypeVar("T")

# reference foot contact: (phase start, phase end, legs in stance), phase in [0, 1)
Schedule = tuple[tuple[float, float, tuple[int, ...]], ...]
_SCHEDULES: dict[str, Schedule] = {
    "trot": (
        (0.0, 0.05, (FL, FR, RL, RR)),
        (0.05, 0.5, (FL, RR)),
        (0.5, 0.55, (FL, FR, RL, RR)),
        (0.55, 1.0, (FR, RL)),
    ),
    "pace": (
        (0.0, 0.05, (FL, FR, RL, RR)),
        (0.05, 0.5, (FR, RR)),
        (0.5, 0.55, (FL, FR, RL, RR)),
        (0.55, 1.0, (FL, RL)),
    ),
    "bound": ((0.0, 0.1, ()), (0.1, 0.5, (FL, FR)), (0.5, 0.6, ()), (0.6, 1.0, (RL, RR))),
    "gallop": ((0.0, 0.1, (RL,)), (0.1, 0.5, (RR,)), (0.5, 0.6, (FL,)), (0.6, 1.0, (FR,))),
}


# recovery test starts, named by what touches the ground: a roll of +90 deg about x turns the left side up,
# so the robot lies on its right side
RECOVERY_TEST_CASES = ("back", "left_side", "right_side")
RECOVERY_KEY_POSE = {"back": 2, "right_side": 3, "left_side": 4}  # indices into the recovery key poses
# recovery's validation starts: each test pose tilted by up to this (rad) in roll and pitch, its joints moved by up
# to this (rad), and dropped from this much higher (m)
RECOVERY_VALIDATION_MOVES = (0.25, 0.1, 0.1)
SPLITS = ("validation", "test")  # evaluation starts that choose a policy, and those that report on it
TEST_SEED_OFFSET = 1_000_000  # test starts' perturbation (and simulator) seeds; validation's are 0, 1, 2, ...


def evaluation_seed(index: int, split: str) -> int:
    """The seed of start `index` of `split`: its perturbation, and the simulator's in the evaluation."""
    return index + (TEST_SEED_OFFSET if split == "test" else 0)


def fallen(truth: GroundTruth) -> bool:
    """Gait termination: a body segment other than a foot on the ground, or tilt beyond 90 deg."""
    return is_fallen(truth.base_orientation, truth.body_ground_contact)


def is_fallen(base_orientation: np.ndarray, body_ground_contact: bool) -> bool:
    """`fallen` from its two inputs, for callers that hold them without a GroundTruth (a bag)."""
    return bool(body_ground_contact or quat_to_matrix(base_orientation)[2, 2] < 0.0)


def reference_contact(gait: str, phi: float) -> np.ndarray:
    """Which feet (FL, FR, RL, RR) should be in stance at gait phase phi in [0, 1)."""
    phi = phi % 1.0
    schedule = TASKS[gait].contact_schedule
    if schedule is None:
        raise ValueError(f"task '{gait}' has no contact schedule (not a gait)")
    for start, stop, legs in schedule:
        if start <= phi < stop:
            out = np.zeros(cv.NUM_LEGS, dtype=bool)
            out[list(legs)] = True
            return out
    raise AssertionError("contact schedules cover [0, 1)")


def _pose(
    legs: tuple[tuple[float, float, float], ...],
    height: float = cv.NOMINAL_HEIGHT,
    roll: float = 0.0,
    pitch: float = 0.0,
) -> InitialPose:
    return InitialPose(height=height, roll=roll, pitch=pitch, joints=cv.leg_pose(*legs))


def _pairs(first: tuple[int, ...], other: tuple[int, ...], mixes) -> list[InitialPose]:
    """Poses with legs `first` at N and `other` at each mix, and the mirror of each."""
    poses = []
    for mix in mixes:
        for a, b in ((N, mix), (mix, N)):
            legs: list[tuple[float, float, float] | None] = [None] * 4
            for i in first:
                legs[i] = a
            for i in other:
                legs[i] = b
            # `first` and `other` name the four legs between them, so no entry is left None
            poses.append(_pose(cast("tuple[tuple[float, float, float], ...]", tuple(legs))))
    return poses


def _recovery_key_poses() -> list[InitialPose]:
    # base heights put the lowest point of the collision geometry on flat ground (within 1 mm), so the
    # settle after a reset neither drops the robot nor pushes it out of the floor (which rolled the
    # side poses 15 deg towards the back at the old 0.16 m)
    side = 1.57
    return [
        _pose((N,) * 4, 0.303),
        _pose(((0.0, -1.66, 2.6),) * 4, 0.12),
        _pose(((0.0, -0.74, 1.69),) * 4, 0.062, roll=3.14),
        _pose(((0.39, -0.785, 0.916),) * 4, 0.275, roll=side),  # on its right side
        _pose(((-0.39, -0.785, 0.916),) * 4, 0.275, roll=-side),  # on its left side
    ]


def _trot_key_poses() -> list[InitialPose]:
    return _pairs((FL, RR), (FR, RL), [(0.0, -1.185, 1.61), (0.0, -1.047, 1.525), (0.0, -0.744, 1.759)])


def _bound_key_poses() -> list[InitialPose]:
    front_a, rear_a = (0.0, -1.13, 1.928), (0.0, -1.075, 1.862)
    front_b, rear_b = (0.0, -0.854, 1.862), (0.0, -1.13, 1.928)
    return [
        _pose((N,) * 4),
        _pose((front_a, front_a, rear_a, rear_a), pitch=-0.231),
        _pose(((0.0, -1.075, 1.862),) * 4),
        _pose((front_b, front_b, rear_b, rear_b), pitch=0.231),
    ]


def _pace_key_poses() -> list[InitialPose]:
    mixes = [(0.0, -1.13, 1.394), (0.0, -1.24, 1.394), (0.0, -1.13, 1.628), (0.0, -1.24, 1.628)]
    poses = _pairs((FL, RL), (FR, RR), mixes)
    return poses[0::2]  # one per mix: left pair N, right pair mixed


def _gallop_key_poses() -> list[InitialPose]:
    bent = (0.0, -1.24, 1.75)
    poses = []
    for leg in range(4):
        legs = [bent] * 4
        legs[leg] = N
        poses.append(_pose(tuple(legs)))
    front, rear = (0.0, -1.24, 1.694), (0.0, -0.44, 1.684)
    poses.append(_pose((front, front, rear, rear)))
    return poses


def _recovery_case(task: TaskSpec, index: int, split: str) -> tuple[str, InitialPose]:
    """Recovery: the three test poses as they are ("test"), or each tilted, its joints moved and dropped from a
    little higher ("validation", seeded by `index`)."""
    name = RECOVERY_TEST_CASES[index % len(RECOVERY_TEST_CASES)]
    pose = task.key_poses[RECOVERY_KEY_POSE[name]]
    if split == "test":
        return name, pose
    rng = np.random.default_rng(evaluation_seed(index, split))
    tilt, bend, lift = RECOVERY_VALIDATION_MOVES
    return f"validation_{index}_{name}", dataclasses.replace(
        pose,
        height=pose.height + lift,  # clear of the ground whatever the tilt
        roll=pose.roll + float(rng.uniform(-tilt, tilt)),
        pitch=pose.pitch + float(rng.uniform(-tilt, tilt)),
        joints=np.clip(pose.joints + rng.uniform(-bend, bend, cv.NUM_JOINTS), cv.JOINT_LOWER, cv.JOINT_UPPER),
    )


def _gait_case(task: TaskSpec, index: int, split: str) -> tuple[str, InitialPose]:
    """Gaits: the stand with joints perturbed ("validation"), or the stand and each key pose in turn, perturbed
    from seeds disjoint from validation's ("test")."""
    if split == "validation":
        rng = np.random.default_rng(evaluation_seed(index, split))
        return f"seed_{index}", InitialPose(joints=cv.NOMINAL_POSE + rng.uniform(-0.05, 0.05, cv.NUM_JOINTS))
    bases = [InitialPose(), *task.key_poses]
    which = index % len(bases)
    base = bases[which]
    rng = np.random.default_rng(evaluation_seed(index, split))
    joints = np.clip(base.joints + rng.uniform(-0.05, 0.05, cv.NUM_JOINTS), cv.JOINT_LOWER, cv.JOINT_UPPER)
    pose = dataclasses.replace(base, joints=joints)
    return f"test_{index}_" + ("stand" if which == 0 else f"key_pose_{which - 1}"), pose


@dataclass(frozen=True)
class TaskKind:
    """What a sort of skill decides beyond its tasks' settings. Each layer that treats kinds differently keeps
    one table keyed by kind name, looked up through `for_kind` (training.rewards, training.evaluate,
    training.recipes, training.demos, a1_saliency.metrics, experiments.comparison,
    scripts.refresh_seeded_evaluations), and tests/test_task_kinds.py checks that every table names every kind:
    a new kind is one entry here and one in each of those, and a missing one is an error, never another kind's
    behaviour."""

    name: str
    has_gait: bool  # a contact schedule and a phase (its tasks name one)
    starts_fallen: bool  # episodes begin lying down: no "fell" in a case, random drops test it further
    test_starts: int | None  # a fixed number of distinct test starts, or None: as many as asked
    evaluation_case: Callable[[TaskSpec, int, str], tuple[str, InitialPose]]


TASK_KINDS: dict[str, TaskKind] = {
    "gait": TaskKind("gait", has_gait=True, starts_fallen=False, test_starts=None, evaluation_case=_gait_case),
    "recovery": TaskKind(
        "recovery",
        has_gait=False,
        starts_fallen=True,
        test_starts=len(RECOVERY_TEST_CASES),
        evaluation_case=_recovery_case,
    ),
}


def for_kind(table: Mapping[str, T], task: TaskSpec, what: str) -> T:
    """`table`'s entry for the task's kind, or one clear error naming the table to extend."""
    if task.kind not in table:
        raise ValueError(f"task kind '{task.kind}' (task '{task.name}') has no entry in {what}; add one")
    return table[task.kind]


@dataclass(frozen=True)
class TaskSpec:
    """What a skill asks for: targets, bounds, discount, initialisation, and what the paper found it relies on."""

    name: str
    kind: str  # one of TASK_KINDS: what sort of skill, which decides its reward terms, metrics and starts
    gait: str | None  # the contact schedule's name; None for a kind without one (recovery)
    desired_velocity: float  # m/s forward (heading x); 0 for recovery
    hip_roll_bound: float | None  # rad; None keeps the joint range
    discount: float
    terminate_early: bool
    random_tilt: float  # rad, roll/pitch range of random-pose initialisation
    random_joint_lower: tuple[float, float, float]
    random_joint_upper: tuple[float, float, float]
    desired_height: float = 0.3
    key_states: tuple[str, ...] = ()  # the states the paper found key for this skill (layout `--states key`)
    key_pose_builder: Callable[[], list[InitialPose]] | None = None  # the paper's key poses (initialisation)
    contact_schedule: Schedule | None = None  # the imitation reference; None for recovery
    swing_height: float = 0.1  # m, the swing-foot height term's target
    one_sided: bool = False  # faster than desired, or feet above the swing height, is not penalised

    def __post_init__(self) -> None:
        if self.kind not in TASK_KINDS:
            raise ValueError(
                f"task '{self.name}' has kind '{self.kind}'; add it to TASK_KINDS or use one of {', '.join(TASK_KINDS)}"
            )
        has_gait = TASK_KINDS[self.kind].has_gait
        if (self.contact_schedule is not None) != has_gait or (self.gait is not None) != has_gait:
            raise ValueError(
                f"task '{self.name}': a {self.kind} task "
                f"{'needs' if has_gait else 'has no'} contact schedule and gait name"
            )

    @property
    def kind_spec(self) -> TaskKind:
        return TASK_KINDS[self.kind]

    @property
    def action_bounds(self) -> ActionBounds:
        return ActionBounds.joint_limits(self.hip_roll_bound)

    @property
    def key_poses(self) -> list[InitialPose]:
        if self.key_pose_builder is None:
            raise ValueError(f"task '{self.name}' has no key poses")
        return self.key_pose_builder()

    def random_pose(self, rng: np.random.Generator) -> InitialPose:
        """Random-pose initialisation: dropped from 0.4 m with random tilt and joints."""
        lo = np.tile(self.random_joint_lower, 4)
        hi = np.tile(self.random_joint_upper, 4)
        return InitialPose(
            height=0.4,
            roll=float(rng.uniform(-self.random_tilt, self.random_tilt)),
            pitch=float(rng.uniform(-self.random_tilt, self.random_tilt)),
            joints=rng.uniform(lo, hi),
        )

    def evaluation_case(self, index: int, split: str = "validation") -> tuple[str, InitialPose]:
        """Start number `index` of a split of test starts.

        "validation" (training's test episodes, which pick `best/`, and snapshot selection): recovery cycles
        through lying on its back, left and right side, each tilted, its joints moved and dropped from a little
        higher (seeded by `index`), so that no start that chooses a policy is one that eval.json reports; gaits
        start from the nominal stand with joints perturbed by up to +-0.05 rad (seeded by `index`). "test"
        (eval.json; never used to choose a policy): recovery the three poses as they are (the criterion is
        defined on them; random drops add more starts no selection saw); gaits cycle through the stand and the
        skill's key poses, each perturbed by up to +-0.05 rad from seeds disjoint from validation's
        (`evaluation_seed`)."""
        if split not in SPLITS:
            raise ValueError(f"split {split!r} is not one of {', '.join(SPLITS)}")
        return self.kind_spec.evaluation_case(self, index, split)

    def initial_pose(self, rng: np.random.Generator, mode: str = "mixed") -> InitialPose:
        """'random', 'key' or 'mixed' (each with probability 1/2, as in the paper)."""
        if mode == "mixed":
            mode = "random" if rng.random() < 0.5 else "key"
        if mode == "random":
            return self.random_pose(rng)
        if mode == "key":
            poses = self.key_poses
            return poses[int(rng.integers(len(poses)))]
        raise ValueError(f"initialisation mode '{mode}' must be random, key or mixed")


_FULL_LO = tuple((cv.JOINT_LOWER[:3]).tolist())
_FULL_HI = tuple((cv.JOINT_UPPER[:3]).tolist())
_GAIT_LO = (-30 * _DEG, -60 * _DEG, 52.5 * _DEG)
_GAIT_HI = (30 * _DEG, 60 * _DEG, 120 * _DEG)

# the paper's key states per skill; pacing and galloping use bounding's ("the same set of states as for bounding").
# policies/seeded/pace_key was trained on the trotting set before this was corrected: its checkpoint keeps it.
_TROT_KEY = ("joint_position", "gravity_vector", "base_linear_velocity")
_BOUND_KEY = (*_TROT_KEY, "base_angular_velocity")


def _gait(name: str, speed: float, hip_roll_bound: float, key_states: tuple[str, ...], **extra: Any) -> TaskSpec:
    """A gait: what every gait shares (the gait period's discount, early termination on a fall, upright random
    starts with the gait joint ranges, its own contact schedule and key-pose function), plus `extra`."""
    return TaskSpec(
        name=name,
        kind="gait",
        gait=name,
        desired_velocity=speed,
        hip_roll_bound=hip_roll_bound,
        discount=0.955,  # 0.5^(1/15): a 0.6 s horizon at 25 Hz
        terminate_early=True,
        random_tilt=0.0,
        random_joint_lower=_GAIT_LO,
        random_joint_upper=_GAIT_HI,
        key_states=key_states,
        key_pose_builder=_KEY_POSE_BUILDERS[name],
        contact_schedule=_SCHEDULES[name],
        **extra,
    )


_KEY_POSE_BUILDERS = {
    "trot": _trot_key_poses,
    "pace": _pace_key_poses,
    "bound": _bound_key_poses,
    "gallop": _gallop_key_poses,
}

TASKS: dict[str, TaskSpec] = {
    "recovery": TaskSpec(
        name="recovery",
        kind="recovery",
        gait=None,
        desired_velocity=0.0,
        hip_roll_bound=None,
        discount=0.995,
        terminate_early=False,
        random_tilt=np.pi,
        random_joint_lower=_FULL_LO,
        random_joint_upper=_FULL_HI,
        key_states=("joint_position", "gravity_vector"),
        key_pose_builder=_recovery_key_poses,
    ),
    "trot": _gait("trot", 0.5, 0.087, _TROT_KEY),
    "pace": _gait("pace", 0.5, 0.087, _BOUND_KEY),
    "bound": _gait("bound", 1.0, 0.52, _BOUND_KEY, swing_height=0.15, one_sided=True),
    "gallop": _gait("gallop", 1.7, 0.26, _BOUND_KEY, desired_height=0.35, one_sided=True),
}
TASK_NAMES: tuple[str, ...] = tuple(TASKS)
DEFAULT_TASK = "trot"  # what a command line trains or measures when it is not told
GAITS: tuple[str, ...] = tuple(n for n, t in TASKS.items() if t.kind_spec.has_gait)
CONTACT_SCHEDULES: dict[str, Schedule] = {n: t.contact_schedule for n, t in TASKS.items() if t.contact_schedule}


def get_task(name: str) -> TaskSpec:
    if name not in TASKS:
        raise ValueError(f"unknown task '{name}'; choose one of {', '.join(TASKS)}")
    return TASKS[name]
