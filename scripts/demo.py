"""`make demo`: the node graph with the shipped policy, a recorded bag, and the saliency/metrics report.

Steps: a1-stack run (lockstep, 10 s, recording) -> a1-saliency analyze -> metrics -> report,
all under out/demo/. The shipped default is policies/scratch/trot_full_sigma05, the trot SAC learned from
scratch that meets the trot criterion on every held-out test start (then the seeded trot, then the standing
policy, whichever is present first).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "out" / "demo"
CONFIG = ROOT / "ros_ws/src/a1_bringup/config/stack_lockstep.yaml"
CANDIDATES = ("scratch/trot_full_sigma05", "seeded/trot_full", "stand_full")


def run(*cmd: str) -> None:
    print("$", " ".join(cmd), flush=True)
    if subprocess.run(cmd, cwd=ROOT).returncode != 0:
        raise SystemExit(f"demo: step failed: {' '.join(cmd)}")


def main() -> None:
    policy = next(ROOT / "policies" / n for n in CANDIDATES if (ROOT / "policies" / n / "policy.json").exists())
    task = json.loads((policy / "policy.json").read_text())["task"]
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    shutil.rmtree(OUT, ignore_errors=True)
    OUT.mkdir(parents=True)
    bag, analysis = OUT / "bag", OUT / "analysis"
    py = sys.executable
    run(
        py,
        "-m",
        "a1_bringup.stack",
        "run",
        str(CONFIG),
        "--policy",
        str(policy),
        "--duration",
        "10",
        "--record",
        str(bag),
        "--log-dir",
        str(OUT / "logs"),
    )
    run(py, "-m", "a1_saliency.cli", "analyze", str(bag), "--policy", str(policy), "--out", str(analysis))
    run(py, "-m", "a1_saliency.cli", "metrics", str(bag), "--task", task, "--out", str(analysis))
    run(py, "-m", "a1_saliency.cli", "report", str(analysis))
    print(f"\ndemo: policy {policy.relative_to(ROOT)}\n  bag     {bag}\n  report  {analysis / 'report.html'}")


if __name__ == "__main__":
    main()
