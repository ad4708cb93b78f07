"""Re-run every shipped policy's evaluation on the current physics; write each result and a comparison.

`python -m scripts.reevaluate_policies [--out docs/physics_reevaluation]`: the same episodes as each
policy's committed eval.json (10 seeded starts for gaits, the three test poses for recovery, plus the
random drops it recorded), with the estimator settings the policy was trained with. The policies'
own eval.json files stay as they were (the figures of the physics they were trained on); summary.json
puts both side by side.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from training.evaluate import evaluate

ROOT = Path(__file__).resolve().parents[1]


def figures(result: dict) -> dict:
    m = result["mean_metrics"]
    out = {"successes": result["successes"], "episodes": result["episodes"], "overall": round(m["overall"], 4)}
    if "mean_forward_velocity" in m:
        out["mean_forward_velocity"] = round(m["mean_forward_velocity"], 4)
    if "random_drops" in result:
        out["random_drops"] = f"{result['random_drops']['successes']}/{result['random_drops']['episodes']}"
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "physics_reevaluation"))
    parser.add_argument("--only", nargs="*", help="policy names (default: every folder in policies/)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    names = args.only or sorted(p.parent.name for p in (ROOT / "policies").glob("*/eval.json"))
    for i, name in enumerate(names, 1):
        folder = ROOT / "policies" / name
        before = json.loads((folder / "eval.json").read_text())
        drops = before.get("random_drops", {}).get("episodes", 0)
        result = evaluate(folder, episodes=before["episodes"], drops=drops)
        result["policy"] = f"policies/{name}"
        (out / f"{name}.json").write_text(json.dumps(result, indent=2) + "\n")
        summary[name] = {"before": figures(before), "after": figures(result)}
        summary_path.write_text(json.dumps(dict(sorted(summary.items())), indent=2) + "\n")
        print(f"[{i}/{len(names)}] {name}: before {summary[name]['before']} after {summary[name]['after']}", flush=True)


if __name__ == "__main__":
    main()
