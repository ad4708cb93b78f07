"""Which feedback a trot relies on, by learner: the study and the moved-start check behind docs/learner_importance/.

  python -m scripts.learner_importance [--out docs/learner_importance] [--work /tmp/learner_importance]

(the study runs in WORK/trot_learner_importance, as `make reproduce` runs its studies; finished runs are kept)

1. `studies/trot_learner_importance.yaml` (the full-state trot from SAC and from CrossQ) on the non-ROS path;
   its summary.json is copied to OUT.
2. The causal check of scripts/training_method_study.py for each policy: the first test starts moved along the
   odometry x axis (OUT/moved_starts.json), since both rank base position, whose x grows as the robot walks.
The README beside them quotes both files (tests/test_quoted_figures.py holds it to them).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from experiments.reproduction import run_studies
from experiments.study import load_study
from scripts.training_method_study import SHIFTS, shifted_starts

ROOT = Path(__file__).resolve().parents[1]
STUDY = "trot_learner_importance"  # studies/trot_learner_importance.yaml
STARTS = 4  # test starts per shift


def main() -> None:
    parser = argparse.ArgumentParser(prog="learner_importance", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "learner_importance")
    parser.add_argument("--work", type=Path, default=Path("/tmp/learner_importance"), help="the study's run folder")
    args = parser.parse_args()
    run_studies(args.work, workers=1, episodes=None, progress=True, only=[STUDY])
    args.out.mkdir(parents=True, exist_ok=True)
    shutil.copy2(args.work / STUDY / "summary.json", args.out / "summary.json")
    study = load_study(ROOT / "studies" / f"{STUDY}.yaml", ROOT)
    moved = {
        "shifts_m": list(SHIFTS),
        "starts": STARTS,
        "policies": {s.name: shifted_starts(str(s.policy), STARTS) for s in study.settings},
    }
    (args.out / "moved_starts.json").write_text(json.dumps(moved, indent=2) + "\n")
    print(f"learner_importance: {args.out}")


if __name__ == "__main__":
    main()
