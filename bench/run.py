"""`make bench`: speed benchmarks, each written as JSON under bench/results/ (ratios measured in-process).

  python -m bench.run [--only NAME ...] [--out DIR]
Benchmarks: pd_loop, env_vs_bare, sac_vs_sb3, crossq_vs_sac, paper_recipe_throughput, ig_vs_captum, graph_lockstep,
graph_events_executor, graph_realtime, sim_sample_cost, codec_vs_rclpy, dds_round_trip, long_bag.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

# name -> "module:function" in bench/, imported only when run: a benchmark of one part imports only that part's
# code, so `bench.before_after` can run the graph benchmarks against old packages that lack what the others import
BENCHMARKS: dict[str, str] = {
    "pd_loop": "simulation:pd_loop",
    "env_vs_bare": "simulation:env_vs_bare",
    "sac_vs_sb3": "learners:sac_vs_sb3",
    "crossq_vs_sac": "learners:crossq_vs_sac",
    "paper_recipe_throughput": "training_throughput:paper_recipe",
    "ig_vs_captum": "saliency_bench:ig_vs_captum",
    "graph_lockstep": "graph:lockstep_rtf",
    "graph_events_executor": "graph:events_executor_trial",
    "graph_realtime": "graph:realtime_latency",
    "sim_sample_cost": "graph:sim_sample_cost",
    "codec_vs_rclpy": "codec:codec_vs_rclpy",
    "dds_round_trip": "dds:round_trip",
    "long_bag": "saliency_bench:long_bag",
}


def benchmark(name: str) -> Callable[[], dict[str, Any]]:
    """The function that runs benchmark `name`."""
    module, function = BENCHMARKS[name].split(":")
    return getattr(importlib.import_module(f"bench.{module}"), function)


def main() -> None:
    parser = argparse.ArgumentParser(prog="bench.run")
    parser.add_argument("--only", nargs="*", choices=list(BENCHMARKS))
    parser.add_argument("--out", default="bench/results")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    context = {
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "load_average_at_start": os.getloadavg()[0],
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    for name in args.only or list(BENCHMARKS):
        print(f"bench: {name} ...", flush=True)
        started = time.perf_counter()
        result = benchmark(name)()
        result["bench_seconds"] = round(time.perf_counter() - started, 1)
        result["context"] = context
        (out / f"{name}.json").write_text(json.dumps(result, indent=2) + "\n")
        print(f"bench: {name}: {json.dumps({k: v for k, v in result.items() if k != 'context'})}", flush=True)


if __name__ == "__main__":
    main()
