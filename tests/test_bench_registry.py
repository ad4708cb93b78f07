"""`make bench`'s registry: every name runs a function of bench/, and running one imports only its own module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_benchmark_name_is_a_function_of_bench():
    from bench.run import BENCHMARKS, benchmark

    assert all(callable(benchmark(name)) for name in BENCHMARKS)


def test_a_graph_benchmark_imports_neither_the_learners_nor_training():
    """So that `bench.before_after` can run it against old packages that lack what the learner benchmarks use."""
    code = (
        "import sys; from bench.run import benchmark; benchmark('graph_lockstep'); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('training', 'torch') or m == 'bench.learners'))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.strip() == "[]"
