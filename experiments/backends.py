"""Run a study's episodes in parallel: local worker processes by default, or a Ray cluster.

Either way the driver writes every result into the same output folder (`runs/<run_id>.json`,
written atomically), so an interrupted study resumes by skipping what is there, and a study
started on a cluster ends with the same files as a local one.
"""

from __future__ import annotations

import json
import multiprocessing
import os
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from tqdm import tqdm

from experiments.execute import run_one
from experiments.study import RunSpec

BACKENDS = ("local", "ray")


def result_path(out: Path, spec: RunSpec) -> Path:
    return out / "runs" / f"{spec.run_id}.json"


def write_result(out: Path, spec: RunSpec, record: dict[str, Any]) -> None:
    path = result_path(out, spec)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp, path)


def pending(out: Path, specs: Iterable[RunSpec]) -> list[RunSpec]:
    return [s for s in specs if not result_path(out, s).exists()]


def _failure(spec: RunSpec, err: BaseException) -> dict[str, Any]:
    return {"run_id": spec.run_id, "spec": spec.to_dict(), "error": f"{type(err).__name__}: {err}"}


def _quiet_worker() -> None:
    """PyBullet prints its banner on stdout at every connect; keep worker processes off the progress bar."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)


def run_local(specs: list[RunSpec], workers: int, on_done: Callable[[RunSpec, dict], None]) -> None:
    if workers <= 1:
        for spec in specs:
            try:
                on_done(spec, run_one(spec.to_dict(), spec.run_id))
            except Exception as err:  # noqa: BLE001 - one failed episode must not stop the study
                on_done(spec, _failure(spec, err))
        return
    context = multiprocessing.get_context("spawn")  # pybullet and torch are not fork-safe
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_quiet_worker) as pool:
        futures = {pool.submit(run_one, s.to_dict(), s.run_id): s for s in specs}
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for future in done:
                spec = futures.pop(future)
                error = future.exception()
                on_done(spec, _failure(spec, error) if error else future.result())


def run_ray(specs: list[RunSpec], workers: int, address: str | None, on_done: Callable[[RunSpec, dict], None]) -> None:
    try:
        import ray
    except ImportError:
        raise SystemExit("a1-bench: the ray backend needs Ray (pip install ray)") from None
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            kwargs["address"] = address
        else:
            kwargs["num_cpus"] = workers
        # workers import the project from the driver's working tree (a shared checkout on a cluster)
        kwargs["runtime_env"] = {"env_vars": {"PYTHONPATH": str(Path(__file__).resolve().parents[1])}}
        ray.init(**kwargs)
    # Ray workers' stdout goes to their own log files (log_to_driver is off)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_one)
        futures = {remote.remote(s.to_dict(), s.run_id): s for s in specs}
        while futures:
            done, _ = ray.wait(list(futures), num_returns=1)
            for ref in done:
                spec = futures.pop(ref)
                try:
                    on_done(spec, ray.get(ref))
                except Exception as err:  # noqa: BLE001 - a task error is recorded, the study goes on
                    on_done(spec, _failure(spec, err))
    finally:
        if started_here:
            ray.shutdown()


def run_specs(
    specs: list[RunSpec],
    out: Path,
    backend: str = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    progress: bool = True,
) -> dict[str, int]:
    """Run what is not done yet; returns counts of skipped, finished and failed runs."""
    if backend not in BACKENDS:
        raise ValueError(f"backend '{backend}' must be one of {', '.join(BACKENDS)}")
    todo = pending(out, specs)
    counts = {"total": len(specs), "skipped": len(specs) - len(todo), "finished": 0, "failed": 0}
    workers = workers or os.cpu_count() or 1
    bar = tqdm(total=len(specs), initial=counts["skipped"], desc="study", unit="run", disable=not progress)

    def on_done(spec: RunSpec, record: dict[str, Any]) -> None:
        if "error" in record:
            counts["failed"] += 1
            tqdm.write(f"a1-bench: run {spec.run_id} failed: {record['error']}")
            errors = out / "errors.jsonl"
            with errors.open("a") as f:
                f.write(json.dumps(record) + "\n")
        else:
            counts["finished"] += 1
            write_result(out, spec, record)
        bar.update(1)

    out.mkdir(parents=True, exist_ok=True)
    try:
        if backend == "ray":
            run_ray(todo, workers, ray_address, on_done)
        else:
            run_local(todo, min(workers, max(len(todo), 1)), on_done)
    finally:
        bar.close()
    return counts
