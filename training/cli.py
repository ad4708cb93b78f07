"""`a1-train`: train a skill (`a1-train train ...`) or evaluate a policy (`a1-train evaluate ...`)."""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import shlex
import sys
from pathlib import Path
from typing import Any

from a1_core.contact import CONTACT_MODES
from a1_core.layouts import NAMED_STATE_SETS
from a1_core.tasks import TASK_NAMES
from a1_sim.config import SCENARIOS

from experiments.backends import BACKENDS
from training.config import INIT_MODES, RunConfig
from training.env import VELOCITY_FRAMES
from training.evaluate import evaluate
from training.first_success import first_success
from training.recipes import PAPER_FREE, PAPER_FREE_SAC, PAPER_STEPS, RECIPES
from training.rewards import PAPER_SCALE
from training.sac import UPDATE_PATHS, SACConfig
from training.select import RANKS, select

# flag -> (the RunConfig field it sets, "sac." for SACConfig's; argparse options): the default of each flag is its
# field's, written once in the dataclasses
FLAGS: dict[str, tuple[str, dict[str, Any]]] = {
    "task": ("task", {"choices": TASK_NAMES}),
    "states": ("states", {"help": f"{', '.join(NAMED_STATE_SETS)}, key or comma-separated state names"}),
    "critic_states": (
        "critic_states",
        {
            "help": "the critics' inputs, when they see more than the actor (an asymmetric actor-critic, SAC "
            "only; a diagnostic, not the paper's): a state set as --states names one"
        },
    ),
    "history": ("history_length", {"type": int, "help": "past samples in the observation"}),
    "history_spacing": ("history_spacing", {"type": int, "help": "control steps between past samples"}),
    "seed": ("seed", {"type": int}),
    "workers": ("workers", {"type": int}),
    "updates_per_step": ("updates_per_step", {"type": float}),
    "smoothing": ("sac.smoothing_coef", {"type": float, "help": "smoothing-loss coefficient c"}),
    "scenario": ("scenario", {"choices": SCENARIOS}),
    "contact": ("contact_mode", {"choices": CONTACT_MODES}),
    "gait_period": ("gait_period", {"type": float}),
    "velocity_frame": (
        "velocity_frame",
        {
            "choices": VELOCITY_FRAMES,
            "help": "measure the velocity reward in the current heading or in the episode's initial heading",
        },
    ),
    "velocity_curriculum": (
        "velocity_curriculum_start",
        {
            "type": float,
            "metavar": "START",
            "help": "desired forward speed to start from (m/s), raised as the policy reaches it; 0 = off",
        },
    ),
    "curriculum_increment": ("velocity_curriculum_increment", {"type": float, "help": "m/s per curriculum step"}),
    "mirror_fraction": (
        "mirror_fraction",
        {
            "type": float,
            "metavar": "SHARE",
            "help": "replace each replay sample, with this probability, by its left-right mirror image (not the "
            "paper's; training/mirror.py); 0 = off",
        },
    ),
    "mirror_loss": (
        "sac.mirror_loss",
        {
            "type": float,
            "metavar": "WEIGHT",
            "help": "the actor's mirror-symmetry loss: WEIGHT x ||mu(s) - mirrored mu(mirrored s)||^2 in rad^2 (SAC "
            "only, not the paper's; training/sac.py); 0 = off",
        },
    ),
    "demo_steps": (
        "demo_steps",
        {"type": int, "help": "seed a fresh run with this many scripted steps (gait or self-righting)"},
    ),
    "demo_stride": ("demo_stride", {"type": float, "help": "scripted gait: hip pitch swing (rad)"}),
    "demo_lift": ("demo_lift", {"type": float, "help": "scripted gait: extra knee bend in swing (rad)"}),
    "demo_pitch_gain": ("demo_pitch_gain", {"type": float, "help": "scripted gait: hip pitch per unit of g_x"}),
    "bc_updates": ("bc_updates", {"type": int, "help": "behaviour-cloning updates on the demonstrations"}),
    "critic_warmup": ("critic_warmup", {"type": int, "help": "critic-only updates after cloning"}),
    "demo_fraction": ("demo_fraction", {"type": float, "help": "share of each batch drawn from the demonstrations"}),
    "bc_weight": ("sac.bc_weight", {"type": float, "help": "Q-filtered behaviour cloning on demonstration samples"}),
    "target_entropy": ("sac.target_entropy", {"type": float, "help": "SAC's entropy target"}),
    "initial_alpha": ("sac.initial_alpha", {"type": float, "help": "SAC's starting temperature"}),
    "update_path": (
        "sac.update_path",
        {"choices": UPDATE_PATHS, "help": "SAC update: autograd (the definition) or hand-written (fast)"},
    ),
    "checkpoint_every": ("checkpoint_every", {"type": int}),
    "start_steps": ("start_steps", {"type": int, "help": "random-action steps before learning"}),
}


def _default(path: str) -> Any:
    """A RunConfig field's default ("sac.x": SACConfig's)."""
    owner, name = (SACConfig, path[4:]) if path.startswith("sac.") else (RunConfig, path)
    return {f.name: f.default for f in dataclasses.fields(owner)}[name]


def _parameter_default(function: Any, name: str) -> Any:
    """The default of `function`'s parameter `name`: a subcommand's defaults are its function's."""
    return inspect.signature(function).parameters[name].default


def build_parser() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser]:
    """The command line and its `train` subcommand."""
    parser = argparse.ArgumentParser(prog="a1-train", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    train = sub.add_parser(
        "train", help="train (or resume) a SAC policy", formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    train.add_argument("--phase", choices=["on", "off"], default=None, help="default: on for gaits")
    train.add_argument("--init", choices=INIT_MODES, default=None)
    train.add_argument(
        "--recipe",
        choices=RECIPES,
        default=_default("recipe"),
        help="paper: the authors' published SAC recipe from scratch; crossq and droq: the same problem learned by "
        "CrossQ or DroQ (training/recipes.py). Each fixes every learning setting: only the flags of the settings in "
        "training/recipes.py's PAPER_FREE apply (task, states, layout, seed, steps, start poses, scenario, estimator, "
        "threads, --overlap, and the departures --velocity-sigma, --critic-states, --mirror-fraction, --mirror-loss, "
        "--velocity-frame; and --updates-per-step for droq)",
    )
    train.add_argument(
        "--steps",
        type=int,
        default=None,
        help=f"environment steps (default {RunConfig.total_steps:,}; paper: {PAPER_STEPS:,})",
    )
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
        help="paper/crossq recipes: the gait velocity terms' scale in m/s "
        f"(default {PAPER_SCALE['velocity_gait']}, the authors' code; the paper's text has 0.5: docs/velocity_term)",
    )
    for flag, (path, options) in FLAGS.items():
        train.add_argument("--" + flag.replace("_", "-"), default=_default(path), **options)
    train.add_argument(
        "--q-filter",
        choices=["on", "off"],
        default="on" if _default("sac.q_filter") else "off",
        help="clone only where the critics prefer the demonstration",
    )
    train.add_argument("--out", type=Path, required=True, help="run folder (resumed if it holds a checkpoint)")
    train.add_argument("--resume-from", type=Path, help="a state_light.pt (no replay buffer) to continue from")
    train.add_argument(
        "--reset-best",
        action="store_true",
        help="with --resume-from, choose best/ afresh (the saved best test return was measured on other starts); "
        "an exact resume of the run folder ignores it",
    )
    ev = sub.add_parser("evaluate", help="roll a policy out from the paper's test poses; write eval.json")
    ev.add_argument("policy", help="policy folder")
    ev.add_argument(
        "--episodes", type=int, default=_parameter_default(evaluate, "episodes"), help="seeded episodes for gaits"
    )
    ev.add_argument("--out", help="JSON path (default: POLICY/eval.json)")
    ev.add_argument(
        "--random-drops",
        type=int,
        default=_parameter_default(evaluate, "drops"),
        help="recovery: also stand up from this many seeded random-pose drops",
    )
    pick = sub.add_parser("select", help="evaluate a run's snapshots; copy the best by the task criterion")
    pick.add_argument("run", help="run folder")
    pick.add_argument(
        "--episodes",
        type=int,
        default=_parameter_default(select, "episodes"),
        help="seeded episodes per policy for gaits",
    )
    pick.add_argument(
        "--rank-by",
        choices=RANKS,
        default=_parameter_default(select, "rank_by"),
        help="criterion: successes, then the overall metric; heading_held: first the episodes that also keep the "
        "base within 15 deg of its start heading (gaits)",
    )
    first = sub.add_parser(
        "first-success", help="the first snapshot of a run that meets the criterion on the test starts"
    )
    first.add_argument("run", help="run folder")
    first.add_argument(
        "--episodes",
        type=int,
        default=_parameter_default(first_success, "episodes"),
        help="seeded test episodes per snapshot for gaits",
    )
    first.add_argument(
        "--from-steps",
        type=int,
        default=_parameter_default(first_success, "from_steps"),
        help="skip snapshots before this many environment steps",
    )
    first.add_argument(
        "--all",
        action="store_true",
        dest="every",
        help="evaluate the snapshots after the first success too, and count those that meet the criterion",
    )
    mean = sub.add_parser(
        "average", help="average each run of consecutive snapshots' actors into RUN/averaged_K/ (a deviation)"
    )
    mean.add_argument("run", help="run folder")
    mean.add_argument("--window", type=int, default=4, help="snapshots per average")
    sweep = sub.add_parser("sweep", help="many resumable runs (seeds, skills, layouts) from a sweep file")
    sweep.add_argument("file", type=Path, help="sweep YAML (see training/sweep.py)")
    sweep.add_argument("--backend", choices=BACKENDS, default=BACKENDS[0])
    sweep.add_argument("--workers", type=int, default=1, help="runs at once (local), or Ray CPUs when it starts Ray")
    sweep.add_argument("--ray-address", help="an existing Ray cluster (default: start a local Ray instance)")
    sweep.add_argument("--summary-only", action="store_true", help="only write the summary of what exists")
    return parser, train


def project_config(args: argparse.Namespace) -> RunConfig:
    """The settings of a `--recipe project` run from its parsed flags."""
    run = {path: getattr(args, flag) for flag, (path, _) in FLAGS.items() if not path.startswith("sac.")}
    sac = {path[4:]: getattr(args, flag) for flag, (path, _) in FLAGS.items() if path.startswith("sac.")}
    return RunConfig(
        **run,
        phase=None if args.phase is None else args.phase == "on",
        init_mode=args.init,
        total_steps=args.steps or RunConfig.total_steps,
        sac=SACConfig(**sac, q_filter=args.q_filter == "on"),
    )


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    parser, train = build_parser()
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
    if args.command == "average":
        from a1_core.checkpoint import CheckpointError

        from training.average import average_run

        try:
            average_run(Path(args.run), args.window)
        except CheckpointError as err:
            raise SystemExit(f"a1-train: {err}") from None
        return
    if args.command == "first-success":
        from training.first_success import main as first_success_main

        torch.set_num_threads(1)
        first_success_main(args.run, args.episodes, args.from_steps, args.every)
        return
    if args.command == "select":
        from training.select import main as select_main

        torch.set_num_threads(1)
        select_main(args.run, args.episodes, args.rank_by)
        return

    torch.set_num_threads(1)
    from training.continuation import resumed_config
    from training.train import Trainer

    command = "a1-train " + shlex.join(argv)
    try:
        cfg = resumed_config(_run_config(train, args), args.out, args.steps)
    except ValueError as err:  # settings that do not go together (RunConfig's checks): one line
        raise SystemExit(f"a1-train: {err}") from None
    Trainer(cfg, args.out, command, args.resume_from, args.reset_best).run()


def _run_config(train: argparse.ArgumentParser, args: argparse.Namespace):
    """The run's settings: the named recipe's, or the project recipe's from every flag."""
    if args.recipe in ("paper", "crossq", "droq"):
        return _recipe_config(train, args)
    if args.velocity_sigma is not None:
        raise SystemExit("a1-train: --velocity-sigma scales the paper reward of --recipe paper or crossq")
    if args.overlap or args.learner_threads is not None:
        raise SystemExit(
            "a1-train: --overlap and --learner-threads belong to the epoch loop of --recipe paper or crossq"
        )
    return project_config(args)


# command-line flag -> RunConfig field (or SACConfig's, PAPER_FREE_SAC), for the settings a paper- or crossq-recipe
# run may choose
_PAPER_FLAGS = {
    **{flag: field for flag, (field, _) in FLAGS.items() if field in PAPER_FREE},
    **{flag: field[4:] for flag, (field, _) in FLAGS.items() if field[4:] in PAPER_FREE_SAC and field[:4] == "sac."},
    "phase": "phase",
    "init": "init_mode",
    "steps": "total_steps",
    "learner_threads": "learner_threads",
    "overlap": "epoch_overlap",
    "velocity_sigma": "velocity_sigma",
}
_RUN_FLAGS = {"command", "recipe", "out", "resume_from", "reset_best"}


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
