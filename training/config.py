"""A training run's settings, stored with every checkpoint so a run resumes exactly as started."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

from a1_core.actions import ActionBounds
from a1_core.layouts import NAMED_STATE_SETS, Layout
from a1_core.tasks import DEFAULT_TASK, TaskSpec, get_task

from training.mirror import BatchMirror, SampleMirror
from training.rewards import REWARDS
from training.sac import SACConfig

INIT_MODES = ("random", "key", "mixed")  # where episodes start: random poses, the key poses, or both
# the layouts whose project-recipe runs start from random poses unless told (`--init`); every other layout (key,
# irrelevant, any list of states) starts from the task's key poses. The from-scratch recipes start every layout
# from random poses (training/recipes.py).
RANDOM_START_LAYOUTS = ("full",)


@dataclass
class RunConfig:
    task: str = DEFAULT_TASK
    states: str = "full"  # a named layout (full, key, irrelevant) or comma-separated state names
    # the critics' inputs when they differ from the actor's (an asymmetric actor-critic; SAC only): a state set
    # as `states` names one, holding every state of the actor's. None: the critics see what the actor sees
    critic_states: str | None = None
    phase: bool | None = None  # default: on for gaits, off for recovery
    history_length: int = 0
    history_spacing: int = 1
    init_mode: str | None = None  # random, key or mixed; default: random for full state, key otherwise
    seed: int = 0
    total_steps: int = 1_000_000
    start_steps: int = 10_000  # uniform random actions before the policy acts
    updates_per_step: float = 1.0
    collect_chunk: int = 250  # env steps per worker between weight syncs (one 10 s episode)
    workers: int = 1
    replay_capacity: int = 1_000_000
    checkpoint_every: int = 25_000
    # continuing from a light state (no replay buffer): critic-only updates until the policy has refilled this many
    light_resume_critic_steps: int = 100_000
    scenario: str = "flat"
    contact_mode: str = "sigmoid"
    gait_period: float = 0.48
    velocity_frame: str = "heading"  # the velocity term's frame: current heading, or the episode's "initial"
    # Velocity curriculum (0 = off): the desired forward speed starts here and rises by `increment`
    # whenever the last 20 episodes average `ratio` of it, until it reaches the task's own. Replayed
    # rewards are relabelled for the current speed, so the critic sees one reward at a time.
    velocity_curriculum_start: float = 0.0
    velocity_curriculum_increment: float = 0.05
    velocity_curriculum_ratio: float = 0.8
    # Demonstrations: a fresh run first rolls out the scripted controller (training/demos.py: the reference
    # gait, or the self-righting routine for recovery) for
    # `demo_steps` steps into the replay buffer, behaviour-clones the actor on it, and trains the critics
    # alone for `critic_warmup` updates; then SAC runs as usual. 0 = off.
    demo_steps: int = 0
    demo_noise: float = 0.03
    demo_stride: float = 0.3  # rad of hip pitch either side of nominal (training/demos.py)
    demo_lift: float = 0.35  # rad of extra knee bend at mid-swing
    demo_pitch_gain: float = 0.0  # rad of hip pitch per unit forward gravity component (0: open loop)
    bc_updates: int = 3000
    critic_warmup: int = 3000
    # Share of every SAC batch drawn from the demonstrations, which are kept apart and never overwritten;
    # with sac.bc_weight > 0 the actor is also cloned (Q-filtered) on those samples. 0 = off.
    demo_fraction: float = 0.0
    # The recipe this run follows ("project" or "paper", see training/recipes.py) and the settings it fixes:
    recipe: str = "project"
    reward: str = "project"  # "project": training/rewards.py's weights; "paper": 0.5 task + 0.5 imitation
    reward_scale: float = 1.0  # rewards are multiplied by this before they enter the replay buffer
    velocity_sigma: float | None = None  # the paper reward's gait velocity scale (None: the authors' 0.25 m/s)
    action_mapping: str = "bounds"  # "bounds": onto the task's bounds; "full_range_clip": the paper's map
    # The paper's loop when > 0: collect at least `epoch_steps` environment steps of whole episodes, then as
    # many gradient steps, then `test_episodes` deterministic test episodes (their mean return picks best/).
    epoch_steps: int = 0
    test_episodes: int = 0
    learner_threads: int = 1  # torch threads for the epoch loop's updates (the workers wait meanwhile)
    epoch_overlap: bool = False  # update on the last epoch's data while the next is collected (training/epochs.py)
    reject_self_intersecting: bool = True  # random start poses with a leg inside the body are drawn again
    # the probability with which each replay sample is replaced by its left-right mirror image (training/mirror.py;
    # a deviation from the paper's recipe). 0 = off
    mirror_fraction: float = 0.0
    sac: SACConfig = field(default_factory=SACConfig)

    def __post_init__(self) -> None:
        task = get_task(self.task)
        if self.reward not in REWARDS:
            raise ValueError(f"reward {self.reward!r} is not one of {', '.join(REWARDS)}")
        if self.action_mapping not in ("bounds", "full_range_clip"):
            raise ValueError(f"action_mapping {self.action_mapping!r} is not bounds or full_range_clip")
        if self.phase is None:
            self.phase = task.kind_spec.has_gait  # the phase input exists where a contact schedule does
        if self.init_mode is None:
            self.init_mode = "random" if self.states in RANDOM_START_LAYOUTS else "key"
        if self.init_mode not in INIT_MODES:
            raise ValueError(f"init_mode {self.init_mode!r} is not one of {', '.join(INIT_MODES)}")
        if isinstance(self.sac, dict):
            tuples = ("hidden", "adam_betas", "critic_hidden")
            values: dict[str, Any] = {k: tuple(v) if k in tuples and v is not None else v for k, v in self.sac.items()}
            self.sac = SACConfig(**values)
        # the task owns the discount (0.955 for gaits, 0.995 for recovery): the config says what the run uses
        self.sac = replace(self.sac, discount=task.discount)
        if self.critic_states is not None:
            if self.demo_steps > 0:
                raise ValueError(
                    "critic_states with demonstrations: behaviour cloning reads the actor's inputs alone; "
                    "drop --demo-steps or --critic-states"
                )
            if self.sac.algorithm != "sac":
                raise ValueError(
                    f"critic_states is for SAC; {self.sac.algorithm}'s critics see the actor's inputs: "
                    "drop --critic-states, or use --recipe paper"
                )
        if self.velocity_frame == "initial" and self.reward == "paper" and not task.kind_spec.has_gait:
            raise ValueError(
                f"velocity_frame 'initial' frames the paper reward's gait velocity terms; task '{self.task}' has "
                "none (its terms are its own): drop --velocity-frame"
            )
        if self.mirror_fraction or self.sac.mirror_loss:
            self._check_mirror(task)
        # a ValueError now, not when training starts: an unknown state, or critics that miss an input of the actor's
        actor, critics = self.layout, self.env_layout  # an unknown state name is its own error, said as it is
        try:
            actor.positions_in(critics)
        except ValueError as error:
            if self.critic_states is None:
                raise
            raise ValueError(
                f"the critics' states ({self.critic_states}) must hold every state of the actor's ({self.states}): "
                f"{error}; add it to --critic-states"
            ) from None

    def _check_mirror(self, task: TaskSpec) -> None:
        """Refuse now what training would refuse when it starts: a share outside (0, 1], a gait with no mirror
        image, actions that do not mirror (mirrored samples and the symmetry loss alike)."""
        if self.mirror_fraction:
            BatchMirror(self.env_layout, task, self.action_bounds, self.mirror_fraction)
        else:
            SampleMirror(self.env_layout, task, self.action_bounds)

    @property
    def action_bounds(self) -> ActionBounds:
        """How this run's actions become joint targets (the exported policy stores the same)."""
        task = get_task(self.task)
        if self.action_mapping == "full_range_clip":
            return ActionBounds.full_range_clipped(task.hip_roll_bound)
        return task.action_bounds

    @property
    def layout(self) -> Layout:
        """The actor's inputs: what the exported policy sees."""
        return self._layout_of(self.states)

    @property
    def env_layout(self) -> Layout:
        """What the environment observes and the replay buffer holds: the critics' inputs."""
        return self.layout if self.critic_states is None else self._layout_of(self.critic_states)

    @property
    def actor_positions(self) -> tuple[int, ...] | None:
        """Where the actor's inputs sit in the environment's observation; None when they are all of it."""
        return None if self.critic_states is None else self.layout.positions_in(self.env_layout)

    def _layout_of(self, states: str) -> Layout:
        if states == "key":
            base = Layout.named(self.task)
        elif "," in states or states not in NAMED_STATE_SETS:
            try:
                base = Layout(tuple(s.strip() for s in states.split(",")))
            except ValueError as error:  # say the named sets too: a misspelt "full" is the likelier slip
                raise ValueError(f"{error}; or one named set: key, {', '.join(NAMED_STATE_SETS)}") from None
        else:
            base = Layout.named(states)
        return Layout(base.states, bool(self.phase), self.history_length, self.history_spacing)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        data = dict(data)
        # runs saved before start poses were checked for self-intersection resume as they started
        data.setdefault("reject_self_intersecting", False)
        # runs saved before the autograd update became the default ran the hand-written one: they resume on it
        if isinstance(data.get("sac"), dict):
            data["sac"] = {"update_path": "manual", **data["sac"]}
        return cls(**data)
