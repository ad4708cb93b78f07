"""`a1-saliency`: which feedback a policy relies on, and how well it performs, from recorded bags.

  a1-saliency analyze BAG [BAG ...] --policy DIR --out DIR
  a1-saliency metrics BAG [BAG ...] [--task T] [--baseline FULL_BAG] [--out DIR]
  a1-saliency report DIR
Bad input (unreadable bag, missing topics, wrong types, layout mismatch, NaN) ends with one error
line and exit code 2.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import NoReturn

import numpy as np
from a1_core.arg_types import positive_int, share
from a1_core.tasks import DEFAULT_TASK, TASK_NAMES

from a1_saliency.saliency import DEFAULT_DTYPE, DTYPE_NAMES, IG_METHODS, KEY_SHARE, PATH_POINTS

EXIT_BAD_INPUT = 2


def _fail(message: str) -> NoReturn:
    print(f"a1-saliency: error: {message}", file=sys.stderr, flush=True)
    raise SystemExit(EXIT_BAD_INPUT)


def _warn(message: str) -> None:
    print(f"a1-saliency: {message}", file=sys.stderr, flush=True)


def cmd_analyze(args: argparse.Namespace) -> None:
    import torch
    from a1_core.controller import PolicyController

    from a1_saliency import figures
    from a1_saliency.analysis import aggregate, analyze_episode, episode_name
    from a1_saliency.bagdata import load_episodes
    from a1_saliency.metrics import metric_names, task_metrics

    _check_out(args.out)
    controller = PolicyController.load(args.policy)
    episodes = [e for bag in args.bags for e in load_episodes(bag, controller.metadata, _warn)]
    for episode in episodes:
        _check_recorded_actions(episode, controller, episode_name(episode), args.allow_other_policy)
    dtype = getattr(torch, args.dtype)
    analyses = [
        analyze_episode(e, controller, args.threshold, args.steps, dtype, method=args.ig_method) for e in episodes
    ]
    seen: dict[str, int] = {}
    for a in analyses:  # one bag given twice, or two bags of one name: keep file names apart
        seen[a.name] = seen.get(a.name, 0) + 1
        if seen[a.name] > 1:
            a.name = f"{a.name}_{seen[a.name]}"
    for a in analyses:
        if not a.s.any():
            _warn(f"warning: {a.name}: the policy's actions do not depend on its inputs (all saliency is zero)")
    out = Path(args.out)
    fig_dir = out / "figures"
    out.mkdir(parents=True, exist_ok=True)
    dt = 1.0 / controller.metadata.estimator.control_rate_hz
    task = controller.metadata.task
    metrics = {}
    for episode, result in zip(episodes, analyses, strict=True):
        name = result.name
        figures.saliency_map(result.s, result.groups, dt, fig_dir, f"saliency_map_{name}", f"Saliency map: {name}")
        figures.over_time(
            result.over_time_names,
            result.over_time,
            dt,
            fig_dir,
            f"over_time_{name}",
            f"Relative importance over time: {name}",
        )
        figures.correlation(
            result.correlation_states,
            result.groups.names,
            fig_dir,
            f"correlation_{name}",
            f"Correlation between states: {name}",
        )
        figures.episode_animation(
            episode.trajectory, result.over_time_names, result.over_time, dt, fig_dir, f"episode_{name}"
        )
        np.savez_compressed(out / f"saliency_{name}.npz", G=result.g, S=result.s, observations=episode.observations)
        with open(out / f"over_time_{name}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time_s", *result.over_time_names])
            w.writerows([[f"{i * dt:.3f}", *(f"{v:.5f}" for v in row)] for i, row in enumerate(result.over_time)])
        if episode.trajectory is not None:
            metrics[name] = task_metrics(episode.trajectory, task)
    summary = aggregate(analyses, args.threshold)
    figures.doughnut(summary["relative_importance_mean"], fig_dir, "doughnut", f"Relative importance ({task})")
    figures.box_states(
        {n: [a.relative[n] for a in analyses] for n in summary["states"]},
        fig_dir,
        "box_states",
        "Relative importance across bags",
    )
    figures.box_dimensions(
        [a.dimension for a in analyses],
        analyses[0].groups,
        fig_dir,
        "box_dimensions",
        "Importance per input dimension across bags",
    )
    with open(out / "importance.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["bag", "state", "relative_importance", "relative_importance_max", "relative_with_phase"])
        for a in analyses:
            for n in a.relative_with_phase:
                w.writerow(
                    [
                        a.name,
                        n,
                        f"{a.relative.get(n, float('nan')):.6f}",
                        f"{a.relative_max.get(n, float('nan')):.6f}",
                        f"{a.relative_with_phase[n]:.6f}",
                    ]
                )
    with open(out / "dimension_importance.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["bag", "entry", "dimension", "importance"])
        for a in analyses:
            for e in episodes[0].entries:
                for i, col in enumerate(range(e.start, e.stop)):
                    w.writerow([a.name, e.label, i, f"{a.dimension[col]:.6f}"])
    analysis = {
        "policy": str(args.policy),
        "task": task,
        "input_source": ", ".join(sorted({e.source for e in episodes})),
        "aggregate": summary,
        "bags": [a.summary() for a in analyses],
    }
    (out / "analysis.json").write_text(json.dumps(analysis, indent=2) + "\n")
    if metrics:
        names = list(metric_names(task))
        _write_metrics(out, metrics, names, None, None)
        figures.metric_bars(metrics, [*names, "overall"], fig_dir, "metrics", f"Task metrics ({task})")
    key = ", ".join(summary["key_states"])
    print(
        f"a1-saliency: {len(analyses)} bag(s) analysed; key states {key} ({100 * summary['key_share']:.1f}%); "
        f"results in {out}"
    )


ACTION_TOLERANCE = 1e-5  # float32 rounding of tanh(network output), with room for summation order


def _check_out(out: str | None) -> None:
    if out is not None and Path(out).exists() and not Path(out).is_dir():
        _fail(f"--out {out} is a file; give a folder for the results")


def _check_recorded_actions(episode, controller, name: str, allowed: bool) -> None:
    """The recorded actions must be this policy's own on the recorded observations: a bag made by other
    weights of the same layout would otherwise be analysed as if this policy had driven it."""
    if episode.actions is None:
        return
    own = np.tanh(np.array([controller.raw_output(o)[:12] for o in episode.observations], dtype=np.float64))
    gap = np.abs(own - episode.actions)
    worst = np.unravel_index(int(np.argmax(gap)), gap.shape)
    if gap[worst] > ACTION_TOLERANCE:
        message = (
            f"{name}: the recorded actions are not this policy's (largest difference {gap[worst]:.3g} at step "
            f"{worst[0]}, joint {worst[1]}); analyse the bag with the policy that recorded it, or pass "
            "--allow-other-policy to analyse it with this one deliberately"
        )
        if not allowed:
            _fail(message)
        _warn(f"warning: {message}")


def _write_metrics(out: Path, metrics: dict, names: list[str], baseline: str | None, s_key: float | None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(
        json.dumps({"metric_names": names, "bags": metrics, "baseline": baseline, "s_key": s_key}, indent=2) + "\n"
    )
    with open(out / "metrics.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["bag", *names, "overall"])
        for bag, values in metrics.items():
            w.writerow([bag, *(f"{values[n]:.5f}" for n in [*names, "overall"])])


def cmd_metrics(args: argparse.Namespace) -> None:
    from a1_saliency import figures
    from a1_saliency.analysis import episode_name
    from a1_saliency.bagdata import load_episode, load_episodes
    from a1_saliency.metrics import key_ratio, metric_names, task_metrics

    _check_out(args.out)
    task = args.task
    metrics = {}
    for bag in args.bags:
        for episode in load_episodes(bag, None, _warn):
            if episode.trajectory is None:
                _fail(f"{bag}: no ground-truth topics (/a1/ground_truth/odom, /a1/ground_truth/feet) for the metrics")
            metrics[episode_name(episode)] = task_metrics(episode.trajectory, task)
    names = list(metric_names(task))
    s_key = None
    if args.baseline:
        base = load_episode(args.baseline, None, _warn)
        if base.trajectory is None:
            _fail(f"{args.baseline}: no ground-truth topics for the baseline metrics")
        full = task_metrics(base.trajectory, task)
        ratios = [key_ratio(m, full, task) for m in metrics.values()]
        s_key = float(np.mean(ratios))
        metrics[f"{Path(args.baseline).name} (baseline)"] = full
    for bag, values in metrics.items():
        shown = "  ".join(f"{n} {values[n]:.3f}" for n in [*names, "overall"])
        print(f"{bag}: {shown}")
    if s_key is not None:
        print(f"s_key against {args.baseline}: {s_key:.3f}")
    if args.out:
        out = Path(args.out)
        _write_metrics(out, metrics, names, args.baseline, s_key)
        figures.metric_bars(metrics, [*names, "overall"], out / "figures", "metrics", f"Task metrics ({task})")


def cmd_report(args: argparse.Namespace) -> None:
    from a1_saliency.report import build_report

    print(f"a1-saliency: report written to {build_report(args.folder)}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="a1-saliency", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="saliency and importance for each bag and across bags")
    a.add_argument("bags", nargs="+")
    a.add_argument("--policy", required=True, help="the policy folder that drove the bags")
    a.add_argument("--out", required=True)
    a.add_argument(
        "--allow-other-policy",
        action="store_true",
        help="analyse bags whose recorded actions differ from this policy's (another policy of the same layout)",
    )
    a.add_argument("--threshold", type=share, default=KEY_SHARE, help="combined share that defines the key states")
    a.add_argument("--steps", type=positive_int, default=PATH_POINTS, help="integrated-gradients path points p")
    a.add_argument("--dtype", choices=DTYPE_NAMES, default=DEFAULT_DTYPE, help="integrated gradients' precision")
    a.add_argument(
        "--ig-method",
        choices=IG_METHODS,
        default=IG_METHODS[0],
        help="auto: exact ReLU-MLP shortcut where the policy allows it; generic: autograd for any policy; relu_mlp: "
        "the shortcut or an error",
    )
    m = sub.add_parser("metrics", help="the paper's task metrics from ground truth")
    m.add_argument("bags", nargs="+")
    m.add_argument("--task", default=DEFAULT_TASK, choices=TASK_NAMES)
    m.add_argument("--baseline", help="a full-state policy's bag, for s_key")
    m.add_argument("--out", help="write metrics.json, metrics.csv and a bar chart here")
    r = sub.add_parser("report", help="one self-contained HTML page from an analysis folder")
    r.add_argument("folder")
    args = parser.parse_args(argv)

    from a1_bag.bagfile import BagError
    from a1_core.checkpoint import CheckpointError

    try:
        {"analyze": cmd_analyze, "metrics": cmd_metrics, "report": cmd_report}[args.command](args)
    except (BagError, CheckpointError, FileNotFoundError) as err:
        _fail(str(err))
    except ValueError as err:
        _fail(str(err))


if __name__ == "__main__":
    main()
