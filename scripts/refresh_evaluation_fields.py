"""Add the fields the evaluation has gained since a shipped eval.json was written, and change nothing else.

`python -m scripts.refresh_evaluation_fields [--only scratch/trot_full ...]`: each policy folder's eval.json on
the held-out split is evaluated again as `a1-train evaluate` does now (the same episodes and random drops). Where
every count and flag the old file held comes out the same and every figure to within TOLERANCE (another machine's
BLAS moves the last digits), the fields it lacks are added, with the largest relative gap found
(`fields_added`), and nothing it held is rewritten; a policy whose figures differ is named, left as it was, and the
command exits 1, so a new field never comes with a silently changed figure.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from training.evaluate import evaluate

ROOT = Path(__file__).resolve().parents[1]
# relative: one evaluation's figures on two machines. A chaotic rollout (a bound's) grows another BLAS's last
# digits to 1e-4 to 1e-2 over 10 s (seeded/trot_full_1hz: s_v 0.2532 on the machine that wrote its eval.json,
# 0.2499 here with the same code, 8cc490d); a count, a flag, or a figure further off is a changed evaluation
TOLERANCE = 2e-2


def _gap(old: float, new: float) -> float:
    if math.isnan(old) or math.isnan(new):
        return 0.0 if math.isnan(old) and math.isnan(new) else math.inf
    return abs(new - old) / max(abs(old), abs(new), 1e-6)


def compare(old: object, new: object, where: str = "") -> tuple[list[str], float]:
    """Where `new` does not hold `old`'s value (a float: beyond TOLERANCE), and the largest relative gap between
    the floats; fields only `new` has are neither."""
    if isinstance(old, dict) and isinstance(new, dict):
        pairs = [(v, new.get(k, KeyError), f"{where}.{k}") for k, v in old.items()]
    elif isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        pairs = [(a, b, f"{where}[{n}]") for n, (a, b) in enumerate(zip(old, new, strict=True))]
    elif isinstance(old, float) and isinstance(new, float):
        gap = _gap(old, new)
        return ([] if gap <= TOLERANCE else [f"{where}: {old} -> {new}"]), gap
    else:
        return ([] if old == new else [f"{where}: {old} -> {new}"]), 0.0
    found = [compare(a, b, w) for a, b, w in pairs]
    return [d for diffs, _ in found for d in diffs], max((g for _, g in found), default=0.0)


def differences(old: object, new: object) -> list[str]:
    return compare(old, new)[0]


def with_new_fields(old: object, new: object) -> object:
    """`old` with the fields only `new` has added, at every depth; every value `old` held stays as it was."""
    if isinstance(old, dict) and isinstance(new, dict):
        return {
            **{k: with_new_fields(v, new[k]) if k in new else v for k, v in old.items()},
            **{k: v for k, v in new.items() if k not in old},
        }
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        return [with_new_fields(a, b) for a, b in zip(old, new, strict=True)]
    return old


STAMP = "fields_added"  # what this script writes into a file it refreshed


def refresh(folder: Path) -> dict:
    """Re-evaluate `folder`; write its eval.json with the new fields if nothing it held changed. What was found:
    whether it was written, the largest relative gap between the figures, and the differences beyond TOLERANCE."""
    path = folder / "eval.json"
    old = json.loads(path.read_text())
    old.pop(STAMP, None)  # refreshed before: compared as it was evaluated
    if (ROOT / old["policy"]).resolve() != folder.resolve():  # it names its policy from the repository root
        return {"written": False, "largest_gap": None, "differences": [f".policy: {old['policy']} is not {folder}"]}
    drops = old.get("random_drops", {}).get("episodes", 0)
    new = evaluate(folder, old["episodes"], drops=drops, split=old["split"])
    new["policy"] = old["policy"]  # the same folder, named as the file names it
    changed, gap = compare(old, new)
    refreshed = with_new_fields(old, new)
    written = not changed and refreshed != old  # nothing to add: the file stays as it was
    if written:
        # the added fields come from this rollout, whose figures are the old ones to within `largest_gap`
        assert isinstance(refreshed, dict)  # an evaluation is a JSON object
        refreshed[STAMP] = {"by": "python -m scripts.refresh_evaluation_fields", "largest_gap": gap}
        path.write_text(json.dumps(refreshed, indent=2) + "\n")
    return {"written": written, "largest_gap": gap, "differences": changed}


def _finite(gap: float | None) -> float | None:
    return gap if gap is not None and math.isfinite(gap) else None


def report(found: dict[str, dict]) -> dict:
    """What was found, as JSON can hold it: an infinite gap (a NaN against a number), or none measured (a file
    naming another policy), is null."""
    finite = {n: {**r, "largest_gap": _finite(r["largest_gap"])} for n, r in found.items()}
    return {"tolerance": TOLERANCE, "policies": finite}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="policy folders under policies/ (default: every one)")
    parser.add_argument("--report", type=Path, help="write what was found for each policy to this JSON file")
    args = parser.parse_args()
    folders = [ROOT / "policies" / f for f in args.only] if args.only else sorted(ROOT.glob("policies/*/*"))
    folders = [f for f in folders if (f / "eval.json").is_file()]
    found = {}
    for n, folder in enumerate(folders, 1):
        name = folder.relative_to(ROOT).as_posix()
        if json.loads((folder / "eval.json").read_text()).get("split") != "test":
            print(f"[{n}/{len(folders)}] {name}: not on the held-out split, skipped", flush=True)
            continue
        found[name] = refresh(folder)
        changed = found[name]["differences"]
        status = (
            f"{len(changed)} figures differ, left as it was: {changed[:3]}"
            if changed
            else ("fields added" if found[name]["written"] else "nothing to add")
        )
        print(f"[{n}/{len(folders)}] {name}: largest gap {found[name]['largest_gap']}; {status}", flush=True)
    if args.report:
        args.report.write_text(json.dumps(report(found), indent=2, allow_nan=False) + "\n")
    failed = [name for name, r in found.items() if r["differences"]]
    if failed:
        sys.exit(f"refresh_evaluation_fields: {len(failed)} evaluations no longer reproduce: {', '.join(failed)}")


if __name__ == "__main__":
    main()
