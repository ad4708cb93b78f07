"""Saliency speed: integrated gradients against captum, and a 15 000-step bag end to end."""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import torch

from bench.graph import ROOT, _policy

if TYPE_CHECKING:
    from a1_core.controller import PolicyController


def _inputs(steps: int) -> tuple[PolicyController, np.ndarray]:
    from a1_core.controller import PolicyController
    from a1_sim.config import SimConfig
    from a1_sim.rollout import rollout

    controller = PolicyController.load(_policy())
    record = rollout(controller, SimConfig(seed=0), duration=steps / 25.0)
    return controller, np.array(record.observations)


def ig_vs_captum(steps: int = 500, chunk: int = 100) -> dict:
    """Same policy and inputs; float64; captum riemann_right with 25 steps, one call per output and chunk.

    Ours is `actor_saliency_g` (the exact ReLU-MLP shortcut for the shipped actor); the generic
    autograd path, which any differentiable policy takes, is timed beside it.
    """
    from a1_saliency.attribution import actor_saliency_g
    from captum.attr import IntegratedGradients as CaptumIG

    torch.set_num_threads(1)
    controller, obs = _inputs(steps)
    actor = controller.actor.double()
    x = torch.as_tensor(obs, dtype=torch.float64)
    timings = {}
    results = {}
    captum = CaptumIG(actor.deterministic)
    warm = x[:chunk]  # one untimed pass of each method first (allocator and kernel warm-up)
    captum.attribute(warm, baselines=torch.zeros_like(warm), target=0, n_steps=25, method="riemann_right")
    for method, size in (("relu_mlp", 32), ("generic", chunk)):
        actor_saliency_g(actor, warm, 25, size, method=method)
        start = time.perf_counter()
        results[method] = actor_saliency_g(actor, x, 25, size, method=method)
        timings[method] = time.perf_counter() - start
    reference = torch.zeros_like(x)
    start = time.perf_counter()
    for j in range(12):
        for s in range(0, len(x), chunk):
            xc = x[s : s + chunk]
            reference[s : s + chunk] += captum.attribute(
                xc, baselines=torch.zeros_like(xc), target=j, n_steps=25, method="riemann_right"
            ).abs()
    t_captum = time.perf_counter() - start
    actor.float()
    return {
        "steps": steps,
        "chunk": chunk,
        "policy": str(_policy().relative_to(ROOT)),
        "max_abs_difference_G": float((results["relu_mlp"] - reference).abs().max()),
        "max_abs_difference_G_generic": float((results["generic"] - reference).abs().max()),
        "ours_s": round(timings["relu_mlp"], 3),
        "generic_s": round(timings["generic"], 3),
        "captum_s": round(t_captum, 3),
        "speedup": round(t_captum / timings["relu_mlp"], 2),
        "speedup_generic": round(t_captum / timings["generic"], 2),
        "goal_speedup": 15.0,
        "goal_max_difference": 1e-5,
    }


def long_bag(steps: int = 15_000) -> dict:
    """Write a 15 000-step bag (10 min at 25 Hz) from a non-ROS rollout, then analyse it end to end."""
    from bench.bagmaker import write_rollout_bag

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        started = time.perf_counter()
        write_rollout_bag(_policy(), tmp / "long", steps)
        t_write = time.perf_counter() - started
        cli = [sys.executable, "-m", "a1_saliency.cli"]
        started = time.perf_counter()
        subprocess.run(
            [*cli, "analyze", str(tmp / "long"), "--policy", str(_policy()), "--out", str(tmp / "out")],
            check=True,
            capture_output=True,
        )
        t_analyze = time.perf_counter() - started
        started = time.perf_counter()
        subprocess.run(
            [*cli, "metrics", str(tmp / "long"), "--task", "trot", "--out", str(tmp / "out")],
            check=True,
            capture_output=True,
        )
        subprocess.run([*cli, "report", str(tmp / "out")], check=True, capture_output=True)
        t_rest = time.perf_counter() - started
        size = sum(f.stat().st_size for f in (tmp / "long").iterdir())
    return {
        "steps": steps,
        "bag_mb": round(size / 2**20, 1),
        "write_bag_s": round(t_write, 1),
        "analyze_s": round(t_analyze, 1),
        "metrics_and_report_s": round(t_rest, 1),
    }
