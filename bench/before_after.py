"""Benchmarks of this tree against an earlier commit, interleaved in one run (after, before, after, ...).

  python -m bench.before_after COMMIT --only graph_lockstep graph_realtime [--pairs N] --out bench/recorded/NAME.json

The earlier commit is checked out as a git worktree and its ROS packages go first on PYTHONPATH, so every
node process runs the old code, while the benchmark code (and so the way each figure is measured) is this
tree's for all three rounds. With --whole-tree the before rounds run from the worktree's root instead (its
bench/, training/ and packages): what the learner benchmarks need, as their code lives outside ros_ws/src.
Run it on an idle machine: the rounds share it with nothing else.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("a1_core", "a1_ros", "a1_sim", "a1_bag", "a1_bag_transport", "a1_policy", "a1_saliency", "a1_bringup")


def _round(only: list[str], pythonpath: str | None, cwd: Path = ROOT) -> dict:
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with tempfile.TemporaryDirectory() as out:
        command = [sys.executable, "-m", "bench.run", "--only", *only, "--out", out]
        subprocess.run(command, cwd=cwd, env=env, check=True)
        return {name: json.loads((Path(out) / f"{name}.json").read_text()) for name in only}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("commit", help="the earlier commit (the 'before' round)")
    parser.add_argument("--only", nargs="+", required=True, help="benchmark names (bench.run's)")
    parser.add_argument("--out", required=True, help="JSON file to write")
    parser.add_argument("--what", default="", help="one line on what changed between the commits")
    parser.add_argument("--pairs", type=int, default=1, help="before/after pairs after the first 'after' round")
    parser.add_argument(
        "--whole-tree",
        action="store_true",
        help="run the before rounds entirely from the earlier commit (its bench/ and training/ too, from its root): "
        "for benchmarks of code outside ros_ws/src (the learners), measured the earlier commit's way",
    )
    args = parser.parse_args()
    describe = ["git", "describe", "--always", "--dirty", "--abbrev=7"]  # "-dirty": uncommitted changes measured
    head = subprocess.run(describe, cwd=ROOT, capture_output=True, text=True, check=True)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "before"
        subprocess.run(["git", "worktree", "add", "--detach", str(tree), args.commit], cwd=ROOT, check=True)
        try:
            paths = [str(tree / "ros_ws/src" / p) for p in PACKAGES] + ([str(tree)] if args.whole_tree else [])
            old = os.pathsep.join(paths)
            result = {"what": args.what, "after": head.stdout.strip(), "before": args.commit}
            result["before_from_its_own_tree"] = args.whole_tree
            rounds: list[tuple[str, str | None]] = [("after_1", None)]
            for pair in range(1, args.pairs + 1):  # interleaved, so a slow spell of the machine hits both
                rounds += [(f"before_{pair}", old), (f"after_{pair + 1}", None)]
            for name, pythonpath in rounds:
                result[name] = _round(args.only, pythonpath, tree if pythonpath and args.whole_tree else ROOT)
                Path(args.out).write_text(json.dumps(result, indent=2) + "\n")  # each round kept as it ends
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)
    print(f"bench: wrote {args.out}")


if __name__ == "__main__":
    main()
