"""`a1-train sweep SWEEP.yaml`: many training runs (seeds x skills x layouts) as independent, resumable runs.

A sweep file names a recipe, an output folder and groups of runs; every list in a group is crossed with the
others (the paper trained 12 policies per skill):

    recipe: paper
    out: runs/sweep_trot
    runs:
      - {task: trot, states: [full, key, irrelevant], seed: [0, 1, 2]}
      - {task: recovery, states: [full, key], seed: 0, args: [--steps, "1000000"]}
      - {task: recovery, states: key, critic_states: [null, full], seed: 0}  # critics as the actor, or full
      - {task: trot, states: key, mirror_fraction: [null, 0.5], seed: 0}  # with and without mirrored samples
      - {task: trot, states: key, mirror_loss: [null, 1.0], seed: 0}  # with and without the symmetry loss

Each run is one `a1-train train` process writing
`<out>/<task>_<states>[_critics_<critic_states>][_mirror<mirror_fraction>][_symmetry<mirror_loss>]_s<seed>/` (run
again, it resumes);
`--backend local` runs `--workers` of them at once here, `--backend ray` as Ray tasks (one per run, each a
process on some node of the cluster: the output folder must be on storage every node sees). When the runs
end (or with `--summary-only`), `<out>/summary.csv` and `summary.md` hold one row per run.
"""

from __future__ import annotations

import csv
import itertools
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

KEYS = ("task", "states", "seed")
OPTIONAL_KEYS = ("critic_states", "mirror_fraction", "mirror_loss", "args")


@dataclass(frozen=True)
class SweepRun:
    task: str
    states: str
    seed: int
    args: tuple[str, ...] = ()
    critic_states: str | None = None  # the critics' inputs when wider than the actor's (--critic-states)
    mirror_fraction: float | None = None  # the mirrored share of each replay batch (--mirror-fraction)
    mirror_loss: float | None = None  # the actor's mirror-symmetry weight (--mirror-loss)

    @property
    def name(self) -> str:
        critics = "" if self.critic_states is None else f"_critics_{self.critic_states.replace(',', '+')}"
        mirrored = "" if self.mirror_fraction is None else f"_mirror{self.mirror_fraction:g}"
        symmetric = "" if self.mirror_loss is None else f"_symmetry{self.mirror_loss:g}"
        return f"{self.task}_{self.states.replace(',', '+')}{critics}{mirrored}{symmetric}_s{self.seed}"

    def argv(self, recipe: str, out: Path) -> list[str]:
        """The `a1-train` arguments of this run."""
        critics = [] if self.critic_states is None else ["--critic-states", self.critic_states]
        mirrored = [] if self.mirror_fraction is None else ["--mirror-fraction", f"{self.mirror_fraction:g}"]
        symmetric = [] if self.mirror_loss is None else ["--mirror-loss", f"{self.mirror_loss:g}"]
        return [
            "train", "--recipe", recipe, "--task", self.task, "--states", self.states, "--seed", str(self.seed),
            *critics, *mirrored, *symmetric, "--out", str(out / self.name), *self.args,
        ]  # fmt: skip


def load_sweep(path: Path) -> tuple[str, Path, list[SweepRun]]:
    """(recipe, output folder, runs) of a sweep file; a malformed one is one SystemExit line."""
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise SystemExit(f"a1-train sweep: cannot read {path}: {err}") from None
    if not isinstance(data, dict) or not isinstance(data.get("runs"), list) or "out" not in data:
        raise SystemExit(f"a1-train sweep: {path} needs 'out' and a list 'runs' (see training/sweep.py)")
    unknown = set(data) - {"recipe", "out", "runs"}
    if unknown:
        raise SystemExit(f"a1-train sweep: {path}: unknown keys {sorted(unknown)}; the keys are recipe, out, runs")
    runs: list[SweepRun] = []
    for index, group in enumerate(data["runs"]):
        if not isinstance(group, dict) or "task" not in group or set(group) - {*KEYS, *OPTIONAL_KEYS}:
            raise SystemExit(
                f"a1-train sweep: {path}: runs[{index}] needs task (and may give states, seed, "
                f"{', '.join(OPTIONAL_KEYS)})"
            )
        lists = [_as_list(group.get(k, default)) for k, default in zip(KEYS, (None, "full", 0), strict=True)]
        lists += [_as_list(group.get(k)) for k in ("critic_states", "mirror_fraction", "mirror_loss")]
        extra = tuple(str(a) for a in group.get("args", []))
        runs += [
            SweepRun(str(t), str(s), int(n), extra, _text(c), _number(m), _number(w))
            for t, s, n, c, m, w in itertools.product(*lists)
        ]
    recipe = str(data.get("recipe", "paper"))
    _check_settings(path, recipe, runs)
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        raise SystemExit(
            f"a1-train sweep: {path} lists a run twice: {sorted({n for n in names if names.count(n) > 1})}"
        )
    return recipe, Path(data["out"]), runs


def _check_settings(path: Path, recipe: str, runs: list[SweepRun]) -> None:
    """Each run's settings made as `a1-train train` makes them, before any run starts: settings that do not go
    together (critics' inputs for a learner without them, an unknown state) are one line naming the run, not a
    failure in each run's log."""
    from training.cli import _run_config, build_parser

    parser, train = build_parser()
    for run in runs:
        try:
            _run_config(train, parser.parse_args(run.argv(recipe, Path("."))))
        except (ValueError, SystemExit) as err:
            raise SystemExit(f"a1-train sweep: {path}: run {run.name}: {err}") from None


def _as_list(value: Any) -> list[Any]:
    return value if isinstance(value, list) else [value]


def _text(value: Any) -> str | None:
    return None if value is None else str(value)


def _number(value: Any) -> float | None:
    return None if value is None else float(value)


def run_one(argv: list[str], log: str) -> int:
    """One training run as its own process, its output in `log`; returns the exit code."""
    with open(log, "a") as out:
        return subprocess.run(
            [sys.executable, "-m", "training.cli", *argv], stdout=out, stderr=subprocess.STDOUT
        ).returncode


def run_sweep(
    recipe: str, out: Path, runs: list[SweepRun], backend: str, workers: int, ray_address: str | None
) -> dict[str, int]:
    """Every run, `workers` at a time (local) or as Ray tasks; exit codes by run name."""
    out.mkdir(parents=True, exist_ok=True)
    jobs = {r.name: (r.argv(recipe, out), str(out / f"{r.name}.log")) for r in runs}
    if backend == "local":
        with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:  # each thread waits on one process
            futures = {name: pool.submit(run_one, argv, log) for name, (argv, log) in jobs.items()}
            return {name: f.result() for name, f in futures.items()}
    import ray

    started_here = not ray.is_initialized()
    if started_here:
        root = str(Path(__file__).resolve().parents[1])
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        kwargs |= {"address": ray_address} if ray_address else {"num_cpus": max(1, workers)}
        ray.init(runtime_env={"env_vars": {"PYTHONPATH": root}}, **kwargs)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_one)
        refs = {name: remote.remote(argv, log) for name, (argv, log) in jobs.items()}
        return {name: int(ray.get(ref)) for name, ref in refs.items()}
    finally:
        if started_here:
            ray.shutdown()


SUMMARY_COLUMNS = (
    "run",
    "task",
    "states",
    "critic_states",
    "mirror_fraction",
    "mirror_loss",
    "seed",
    "env_steps",
    "wall_h",
    "best_test_return",
    "last_test_velocity",
)


def summarise(out: Path, runs: list[SweepRun]) -> list[dict[str, str]]:
    """One row per run from its own log.csv (runs without one yet are listed as not started)."""
    rows = []
    for run in runs:
        log = out / run.name / "log.csv"
        row = {"run": run.name, "task": run.task, "states": run.states, "seed": str(run.seed)}
        row["critic_states"] = run.critic_states or "as the actor"
        row["mirror_fraction"] = "none" if run.mirror_fraction is None else f"{run.mirror_fraction:g}"
        row["mirror_loss"] = "none" if run.mirror_loss is None else f"{run.mirror_loss:g}"
        records = list(csv.DictReader(open(log, newline=""))) if log.exists() else []  # noqa: SIM115
        if records:
            last = records[-1]
            tests = [float(r["test_return"]) for r in records if r.get("test_return") not in (None, "", "nan")]
            row |= {
                "env_steps": last["env_steps"],
                "wall_h": f"{float(last['wall_s']) / 3600:.2f}",
                "best_test_return": f"{max(tests):.1f}" if tests else "",
                "last_test_velocity": last.get("test_velocity", "") or "",
            }
        else:
            row |= {"env_steps": "not started"}
        rows.append(row)
    with open(out / "summary.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, SUMMARY_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| " + " | ".join(SUMMARY_COLUMNS) + " |", "|" + " --- |" * len(SUMMARY_COLUMNS)]
    lines += ["| " + " | ".join(r.get(c, "") for c in SUMMARY_COLUMNS) + " |" for r in rows]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return rows


def main(path: Path, backend: str, workers: int, ray_address: str | None, summary_only: bool) -> None:
    recipe, out, runs = load_sweep(path)
    if not summary_only:
        print(f"a1-train sweep: {len(runs)} runs into {out} ({backend}, {workers} at a time)", flush=True)
        codes = run_sweep(recipe, out, runs, backend, workers, ray_address)
        failed = {name: code for name, code in codes.items() if code != 0}
        for name, code in failed.items():
            print(f"a1-train sweep: {name} exited with {code}; see {out / (name + '.log')}", flush=True)
    rows = summarise(out, runs)
    print(f"a1-train sweep: summary of {len(rows)} runs in {out / 'summary.md'}", flush=True)
    if not summary_only and failed:
        raise SystemExit(2)
