"""Named training recipes: every setting a recipe fixes, in one place.

"paper" is the authors' published training configuration (facts from their released configuration
and environment; training/README.md lists each one and every deviation): reward 0.5 task + 0.5
imitation scaled by 0.1 into the replay buffer; epochs of 5000 environment steps of whole episodes,
5000 gradient steps, 4 deterministic test episodes; batch 128, tau 0.001, AdamW 3e-4 with weight
decay 1e-6, 256x256 ReLU; temperature from 1 kept in [0.001, 5], target entropy -12; log-std
clipped to [-10, 2]; small actor and He-scaled critic initialisation; the smoothing loss as a mean
over the 12 joints with coefficient 0.5 for gaits and 1 for recovery (the project's sum with c / 12);
actions mapped onto the full joint range and then clipped to the task's bounds; 2.5M steps; no
demonstrations, no cloning, no curriculum.

"crossq" keeps everything of "paper" that defines the problem (reward, replay scale, action mapping,
smoothing loss, actor network and initialisation, discount, target entropy, test episodes picking best/)
and swaps the learner for CrossQ (training/crossq.py) with its authors' settings: no target networks,
batch-renormalised critics, Adam 1e-3 with beta1 0.5 and no weight decay, batch 256, the actor every third
update, no temperature bounds. Epochs are 2500 steps with 2 test episodes and always overlapped (updates on
one core beside the collection on the other): policy lag of one epoch, for the 1.5x throughput measured on
the paper recipe. Deviation from CrossQ's publication: critics 256 wide, not 2048 (on one core an update at
width 1024 already costs 7.5x one at 256: bench/recorded/crossq_vs_sac.json).

"droq" keeps the same problem and swaps the learner for DroQ (training/droq.py) with its authors' settings:
dropout 0.01 and layer normalisation in the two critics, target networks at tau 0.005, Adam 3e-4, batch 256,
20 critic updates per environment step (`--updates-per-step`) and the actor once per environment step. Epochs
of 2500 steps with 2 test episodes, overlapped, as crossq's.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from a1_core.tasks import for_kind, get_task

from training.config import RunConfig
from training.sac import SACConfig

RECIPES = ("project", "paper", "crossq", "droq")
PAPER_STEPS = 2_500_000  # 500 epochs of 5000 environment steps
# the authors' smoothing-loss coefficient per task kind (their configuration: gaits 0.5, self-righting 1.0)
PAPER_SMOOTHING: dict[str, float] = {"gait": 0.5, "recovery": 1.0}  # one entry per a1_core.tasks.TASK_KINDS

# the only settings a paper-recipe run takes from the command line
PAPER_FREE = {"task", "states", "phase", "history_length", "history_spacing", "init_mode", "seed", "total_steps"}
PAPER_FREE |= {"scenario", "contact_mode", "gait_period", "checkpoint_every", "learner_threads", "epoch_overlap"}
PAPER_FREE |= {"light_resume_critic_steps"}  # how a continuation refills, not how the paper trains
PAPER_FREE |= {"velocity_sigma"}  # 0.25 m/s in the authors' code, 0.5 in the paper's text (docs/velocity_term)
PAPER_FREE |= {"critic_states"}  # a diagnostic that departs from the paper: critics that see more than the actor
PAPER_FREE |= {"mirror_fraction"}  # departs from the paper too: mirrored replay samples (training/mirror.py)
PAPER_FREE |= {"velocity_frame"}  # and the gait velocity terms in the episode's first heading (training/rewards.py)
# the learner's settings (SACConfig's) a paper-recipe run takes, by the same name: departures from the paper
PAPER_FREE_SAC = {"mirror_loss"}  # the actor's mirror-symmetry loss (training/sac.py)


def paper_config(**choices: Any) -> RunConfig:
    """The paper's recipe for `choices` (task, states, seed, ...: only the PAPER_FREE and PAPER_FREE_SAC settings)."""
    learner = {k: choices.pop(k) for k in PAPER_FREE_SAC & set(choices)}
    unknown = set(choices) - PAPER_FREE
    if unknown:
        raise ValueError(f"--recipe paper fixes {', '.join(sorted(unknown))}; drop them or use --recipe project")
    values: dict[str, Any] = dict(
        recipe="paper",
        # every layout from the same random starts, so key against full changes the inputs alone (the project
        # recipe's layout-dependent default, key poses for all but the full state, confounded two runs)
        init_mode="random",
        reward="paper",
        reward_scale=0.1,
        action_mapping="full_range_clip",
        epoch_steps=5000,
        test_episodes=4,
        start_steps=10_000,
        total_steps=PAPER_STEPS,
        replay_capacity=1_000_000,
        checkpoint_every=25_000,
        learner_threads=2,
        sac=SACConfig(
            lr=3e-4,
            weight_decay=1e-6,
            tau=0.001,
            batch_size=128,
            hidden=(256, 256),
            target_entropy=-12.0,
            initial_alpha=1.0,
            smoothing_coef=for_kind(
                PAPER_SMOOTHING, get_task(choices.get("task", RunConfig.task)), "training.recipes.PAPER_SMOOTHING"
            )
            / 12.0,  # the authors' coefficient is on the mean over the 12 joints
            optimizer="adamw",
            alpha_min=0.001,
            alpha_max=5.0,
            log_std_min=-10.0,
            init="paper",
            update_path="manual",  # the hand-written fast path (equal to autograd's, tests/test_backprop.py)
            **learner,
        ),
    )
    if choices.get("epoch_overlap") and "learner_threads" not in choices:
        values["learner_threads"] = 1  # the workers run beside the learner: one core each
    values.update(choices)
    return RunConfig(**values)


def crossq_config(**choices: Any) -> RunConfig:
    """CrossQ on the paper's problem for `choices` (the PAPER_FREE settings)."""
    paper = paper_config(**({"epoch_overlap": True} | choices))
    sac = replace(
        paper.sac,
        algorithm="crossq",
        lr=1e-3,
        adam_betas=(0.5, 0.999),
        optimizer="adam",
        weight_decay=0.0,
        batch_size=256,
        policy_delay=3,
        alpha_min=0.0,
        alpha_max=None,
        tau=1.0,  # no target networks (recorded for clarity; CrossQ never reads it)
        update_path="autograd",  # CrossQ's own update (and DroQ's) is written in autograd
    )
    return replace(paper, recipe="crossq", epoch_steps=2500, test_episodes=2, sac=sac)


DROQ_UPDATES_PER_STEP = 20  # the update-to-data ratio of DroQ's publication; `--updates-per-step` changes it


def droq_config(**choices: Any) -> RunConfig:
    """DroQ on the paper's problem: the PAPER_FREE settings and `updates_per_step` (the ratio)."""
    ratio = float(choices.pop("updates_per_step", DROQ_UPDATES_PER_STEP))
    paper = paper_config(**({"epoch_overlap": True} | choices))
    sac = replace(
        paper.sac,
        algorithm="droq",
        lr=3e-4,
        optimizer="adam",
        weight_decay=0.0,
        batch_size=256,
        tau=0.005,
        dropout=0.01,
        policy_delay=max(1, round(ratio)),  # the actor once per environment step
        alpha_min=0.0,
        alpha_max=None,
        update_path="autograd",
    )
    return replace(paper, recipe="droq", epoch_steps=2500, test_episodes=2, updates_per_step=ratio, sac=sac)


def recipe_config(recipe: str, **choices: Any) -> RunConfig:
    """The named recipe's settings ("paper", "crossq" or "droq")."""
    if recipe == "crossq":
        return crossq_config(**choices)
    if recipe == "droq":
        return droq_config(**choices)
    return paper_config(**choices)
