"""`a1-bench`: run a study file (`a1-bench run STUDY.yaml --out DIR`), list its runs, or rebuild its report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from a1_core.arg_types import positive_float, positive_int

from experiments.backends import BACKENDS
from experiments.study import PATHS

EXIT_BAD_INPUT = 2


STUDIES_OUT = "out/studies"  # make reproduce's study folders


def _fail(message: str) -> None:
    print(f"a1-bench: error: {message}", file=sys.stderr, flush=True)
    raise SystemExit(EXIT_BAD_INPUT)


def _load(args: argparse.Namespace):
    from experiments.study import StudyError, load_study

    try:
        study = load_study(args.study, args.root)
    except StudyError as err:
        _fail(str(err))
    if getattr(args, "episodes", None):
        study.episodes = args.episodes
    if getattr(args, "path", None):
        study.path = args.path
    if getattr(args, "duration", None):
        study.duration = args.duration
    return study


def cmd_run(args: argparse.Namespace) -> int:
    study = _load(args)  # a bad study file is refused before the runners and the plotting load

    from experiments.backends import run_specs
    from experiments.report import build_report
    from experiments.summary import load_results, summarise, write_tables

    out = Path(args.out)
    specs = study.expand()
    if args.limit:
        specs = specs[: args.limit]
    print(f"a1-bench: study {study.name}: {len(specs)} runs on the {study.path} path, backend {args.backend}")
    counts = run_specs(specs, out, args.backend, args.workers, args.ray_address, progress=not args.quiet)
    records = load_results(study, out)
    summary = summarise(study, records)
    write_tables(summary, records, out)
    page = build_report(out)
    print(
        f"a1-bench: {counts['finished']} run, {counts['skipped']} already done, {counts['failed']} failed; "
        f"report: {page}"
    )
    return 1 if counts["failed"] else 0


def cmd_list(args: argparse.Namespace) -> int:
    study = _load(args)
    for spec in study.expand():
        print(spec.run_id, spec.path, spec.policy)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from experiments.report import build_report

    try:
        print(build_report(args.out))
    except FileNotFoundError as err:
        _fail(str(err))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from experiments.reproduction import reproduce
    from experiments.reproduction_page import REPRODUCTION_STUDIES

    unknown = sorted(set(args.studies or ()) - set(REPRODUCTION_STUDIES))
    if unknown:
        _fail(f"unknown page study {unknown}: choose from {', '.join(REPRODUCTION_STUDIES)}")
    if args.render_only:
        from experiments.reproduction import rerender

        ignored = [
            flag
            for flag, given in (
                ("--studies", args.studies is not None),
                ("--episodes", args.episodes is not None),
                ("--workers", args.workers is not None),
                ("--studies-out", args.studies_out != STUDIES_OUT),
            )
            if given
        ]
        if ignored:
            _fail(f"--render-only runs no study: drop {', '.join(ignored)}, or drop --render-only to run the studies")

        try:
            page = rerender(Path(args.out))
        except FileNotFoundError as error:
            _fail(str(error))
        print(f"a1-bench: reproduction page: {page}")
        return 0
    page = reproduce(
        Path(args.out), Path(args.studies_out), args.workers, args.episodes, not args.quiet, args.studies or None
    )
    print(f"a1-bench: reproduction page: {page}")
    return 0


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="a1-bench", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a study (resumes: finished runs are skipped)")
    run.add_argument("study", help="study YAML (see studies/)")
    run.add_argument("--out", required=True, help="output folder (runs/, tables, figures, report.html)")
    run.add_argument("--backend", choices=BACKENDS, default=BACKENDS[0])
    run.add_argument("--workers", type=positive_int, help="parallel runs (default: the CPU count; Ray: local CPUs)")
    run.add_argument("--ray-address", help="an existing Ray cluster (default: start a local Ray instance)")
    run.add_argument("--episodes", type=positive_int, help="override the study's episodes per setting and scenario")
    run.add_argument("--duration", type=positive_float, help="override the study's episode length (s)")
    run.add_argument("--path", choices=PATHS, help="override the study's path")
    run.add_argument("--limit", type=positive_int, help="only the first N runs (a quick look)")
    run.add_argument("--root", help="folder that policy paths are relative to (default: current folder)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    lst = sub.add_parser("list", help="print the runs a study expands to")
    lst.add_argument("study")
    lst.add_argument("--root")
    rep = sub.add_parser("report", help="rebuild report.html from a study folder's summary.json")
    rep.add_argument("out")
    repro = sub.add_parser("reproduce", help="run the shipped studies and write the paper-comparison page")
    repro.add_argument("--out", default="docs/reproduction", help="where index.html and reproduction.json go")
    repro.add_argument("--studies-out", default=STUDIES_OUT, help="study folders (resumable)")
    repro.add_argument("--workers", type=positive_int)
    repro.add_argument("--episodes", type=positive_int, help="override every study's episodes (a quick look)")
    repro.add_argument("--quiet", action="store_true")
    repro.add_argument(
        "--render-only",
        action="store_true",
        help="write the page again from the summaries under OUT/studies and today's policy files; runs no study",
    )
    repro.add_argument(
        "--studies", nargs="*", help="only these of the page's studies (a partial page; it lists what it left out)"
    )
    args = parser.parse_args(argv)
    handler = {"run": cmd_run, "list": cmd_list, "report": cmd_report, "reproduce": cmd_reproduce}[args.command]
    raise SystemExit(handler(args))


if __name__ == "__main__":
    main()
