"""`a1-train`: train a skill (`a1-train train ...`) or evaluate a policy (`a1-train evaluate ...`)."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from a1_core.tasks import TASK_NAMES


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="a1-train", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    train = sub.add_parser("train", help="train (or resume) a SAC policy")
    train.add_argument("--task", default="trot", choices=TASK_NAMES)
    train.add_argument("--states", default="full", help="full, key, irrelevant or comma-separated state names")
    train.add_argument("--phase", choices=["on", "off"], default=None, help="default: on for gaits")
    train.add_argument("--history", type=int, default=0, help="past samples in the observation")
    train.add_argument("--history-spacing", type=int, default=1, help="control steps between past samples")
    train.add_argument("--init", choices=["random", "key", "mixed"], default=None)
    train.add_argument("--seed", type=int, default=0)
    train.add_argument(
        "--recipe",
        choices=["project", "paper", "crossq", "droq"],
        default="project",
        help="paper: the authors' published SAC recipe from scratch; crossq and droq: the same problem learned by "
        "CrossQ or DroQ (training/recipes.py). Each fixes every learning setting, so only the task, states, layout, "
        "seed, steps, scenario and estimator flags apply (and --updates-per-step for droq)",
    )
    train.add_argument("--steps", type=int, default=None, help="environment steps (default 1M; paper: 2.5M)")
    train.add_argument("--learner-threads", type=int, default=None, help="paper/crossq recipes: threads for updates")
    train.add_argument(
        "--overlap",
        action="store_true",
        default=None,
        help="paper recipe: update on the last epoch's data while the next is collected (one epoch of policy lag; "
        "crossq always does)",
    )
    train.add_argument(
        "--velocity-sigma",
        type=float,
        default=None,
        help="paper/crossq recipes: the gait velocity terms' scale in m/s (default 0.25, the authors' code; "
        "the paper's text has 0.5: docs/velocity_term)",
    )
    train.add_argument("--workers", type=int, default=1)
    train.add_argument("--updates-per-step", type=float, default=1.0)
    train.add_argument("--smoothing", type=float, default=1.0, help="smoothing-loss coefficient c")
    train.add_argument("--scenario", default="flat", choices=["flat", "rough"])
    train.add_argument("--contact", default="sigmoid", choices=["sigmoid", "normalized"])
    train.add_argument("--gait-period", type=float, default=0.48)
    train.add_argument(
        "--velocity-frame",
        choices=["heading", "initial"],
        default="heading",
        help="measure the velocity reward in the current heading or in the episode's initial heading",
    )
    train.add_argument(
        "--velocity-curriculum",
        type=float,
        default=0.0,
        metavar="START",
        help="desired forward speed to start from (m/s), raised as the policy reaches it; 0 = off",
    )
    train.add_argument("--curriculum-increment", type=float, default=0.05, help="m/s per curriculum step")
    train.add_argument(
        "--demo-steps",
        type=int,
        default=0,
        help="seed a fresh run with this many scripted steps (gait or self-righting)",
    )
    train.add_argument("--demo-stride", type=float, default=0.3, help="scripted gait: hip pitch swing (rad)")
    train.add_argument("--demo-lift", type=float, default=0.35, help="scripted gait: extra knee bend in swing (rad)")
    train.add_argument(
        "--demo-pitch-gain", type=float, default=0.0, help="scripted gait: hip pitch per unit of g_x (0: open loop)"
    )
    train.add_argument("--bc-updates", type=int, default=3000, help="behaviour-cloning updates on the demonstrations")
    train.add_argument("--critic-warmup", type=int, default=3000, help="critic-only updates after cloning")
    train.add_argument(
        "--demo-fraction", type=float, default=0.0, help="share of each batch drawn from the demonstrations"
    )
    train.add_argument(
        "--bc-weight", type=float, default=0.0, help="Q-filtered behaviour cloning on demonstration samples"
    )
    train.add_argument(
        "--q-filter", choices=["on", "off"], default="on", help="clone only where the critics prefer the demonstration"
    )
    train.add_argument("--target-entropy", type=float, default=-12.0, help="SAC's entropy target")
    train.add_argument("--initial-alpha", type=float, default=1.0, help="SAC's starting temperature")
    train.add_argument("--checkpoint-every", type=int, default=25_000)
    train.add_argument("--start-steps", type=int, default=10_000, help="random-action steps before learning")
    train.add_argument("--out", type=Path, required=True, help="run folder (resumed if it holds a checkpoint)")
    train.add_argument("--resume-from", type=Path, help="a state_light.pt (no replay buffer) to continue from")
    ev = sub.add_parser("evaluate", help="roll a policy out from the paper's test poses; write eval.json")
    ev.add_argument("policy", help="policy folder")
    ev.add_argument("--episodes", type=int, default=10, help="seeded episodes for gaits")
    ev.add_argument("--out", help="JSON path (default: POLICY/eval.json)")
    ev.add_argument(
        "--random-drops", type=int, default=0, help="recovery: also stand up from this many seeded random-pose drops"
    )
    pick = sub.add_parser("select", help="evaluate a run's snapshots; copy the best by the task criterion")
    pick.add_argument("run", help="run folder")
    pick.add_argument("--episodes", type=int, default=3, help="seeded episodes per policy for gaits")
    sweep = sub.add_parser("sweep", help="many resumable runs (seeds, skills, layouts) from a sweep file")
    sweep.add_argument("file", type=Path, help="sweep YAML (see training/sweep.py)")
    sweep.add_argument("--backend", choices=["local", "ray"], default="local")
    sweep.add_argument("--workers", type=int, default=1, help="runs at once (local), or Ray CPUs when it starts Ray")
    sweep.add_argument("--ray-address", help="an existing Ray cluster (default: start a local Ray instance)")
    sweep.add_argument("--summary-only", action="store_true", help="only write the summary of what exists")
    args = parser.parse_args(argv)
    if args.command == "sweep":
        from training.sweep import main as sweep_main

        sweep_main(args.file, args.backend, args.workers, args.ray_address, args.summary_only)
        return

    import torch

    if args.command == "evaluate":
        from a1_core.checkpoint import CheckpointError

        from training.evaluate import main as evaluate_main

        torch.set_num_threads(1)
        try:
            evaluate_main(args.policy, args.out, args.episodes, args.random_drops)
        except CheckpointError as err:
            raise SystemExit(f"a1-train: {err}") from None
        return
    if args.command == "select":
        from training.select import main as select_main

        torch.set_num_threads(1)
        select_main(args.run, args.episodes)
        return

    torch.set_num_threads(1)
    from training.config import RunConfig
    from training.sac import SACConfig
    from training.train import Trainer, resumed_config

    command = "a1-train " + shlex.join(argv)
    if args.recipe in ("paper", "crossq", "droq"):
        cfg = resumed_config(_recipe_config(train, args), args.out, args.steps)
        Trainer(cfg, args.out, command, args.resume_from).run()
        return
    if args.velocity_sigma is not None:
        raise SystemExit("a1-train: --velocity-sigma scales the paper reward of --recipe paper or crossq")
    if args.overlap or args.learner_threads is not None:
        raise SystemExit(
            "a1-train: --overlap and --learner-threads belong to the epoch loop of --recipe paper or crossq"
        )
    cfg = RunConfig(
        task=args.task,
        states=args.states,
        phase=None if args.phase is None else args.phase == "on",
        history_length=args.history,
        history_spacing=args.history_spacing,
        init_mode=args.init,
        seed=args.seed,
        total_steps=args.steps or 1_000_000,
        workers=args.workers,
        updates_per_step=args.updates_per_step,
        scenario=args.scenario,
        contact_mode=args.contact,
        gait_period=args.gait_period,
        velocity_frame=args.velocity_frame,
        checkpoint_every=args.checkpoint_every,
        start_steps=args.start_steps,
        velocity_curriculum_start=args.velocity_curriculum,
        velocity_curriculum_increment=args.curriculum_increment,
        demo_steps=args.demo_steps,
        demo_stride=args.demo_stride,
        demo_lift=args.demo_lift,
        demo_pitch_gain=args.demo_pitch_gain,
        bc_updates=args.bc_updates,
        critic_warmup=args.critic_warmup,
        demo_fraction=args.demo_fraction,
        sac=SACConfig(
            smoothing_coef=args.smoothing,
            initial_alpha=args.initial_alpha,
            bc_weight=args.bc_weight,
            q_filter=args.q_filter == "on",
            target_entropy=args.target_entropy,
        ),
    )
    Trainer(resumed_config(cfg, args.out, args.steps), args.out, command, args.resume_from).run()


# command-line flag -> RunConfig field, for the settings a paper- or crossq-recipe run may choose
_PAPER_FLAGS = {
    "task": "task",
    "states": "states",
    "phase": "phase",
    "history": "history_length",
    "history_spacing": "history_spacing",
    "init": "init_mode",
    "seed": "seed",
    "steps": "total_steps",
    "scenario": "scenario",
    "contact": "contact_mode",
    "gait_period": "gait_period",
    "checkpoint_every": "checkpoint_every",
    "learner_threads": "learner_threads",
    "overlap": "epoch_overlap",
    "velocity_sigma": "velocity_sigma",
}
_RUN_FLAGS = {"command", "recipe", "out", "resume_from"}


def _recipe_config(parser: argparse.ArgumentParser, args: argparse.Namespace):
    """The named recipe with the flags it allows; any other flag given is one clear error."""
    from training.recipes import recipe_config

    free = {**_PAPER_FLAGS, **({"updates_per_step": "updates_per_step"} if args.recipe == "droq" else {})}
    fixed = [
        name
        for name, value in vars(args).items()
        if name not in free and name not in _RUN_FLAGS and value != parser.get_default(name)
    ]
    if fixed:
        flags = ", ".join("--" + name.replace("_", "-") for name in fixed)
        raise SystemExit(
            f"a1-train: --recipe {args.recipe} fixes {flags}; drop them, or use --recipe project to set them"
        )
    choices = {field: getattr(args, flag) for flag, field in _PAPER_FLAGS.items() if getattr(args, flag) is not None}
    if args.recipe == "droq" and args.updates_per_step != parser.get_default("updates_per_step"):
        choices["updates_per_step"] = args.updates_per_step  # the ratio (default: the recipe's 20)
    if "phase" in choices:
        choices["phase"] = choices["phase"] == "on"
    return recipe_config(args.recipe, **choices)


if __name__ == "__main__":
    main()
