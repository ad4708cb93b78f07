"""The shipped policies' files as the comparison reads them: each folder's policy.json and eval.json, keyed by its
path under policies/ ("seeded/trot_full"), or by its full path for a folder elsewhere (a study may analyse a run
folder). Reading happens here; experiments/comparison.py only looks the data up."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "policies"
Policies = dict[str, dict[str, Any]]  # key -> {"policy": policy.json's content, "eval": eval.json's, or None}


def policy_key(folder: Path) -> str:
    """The key of a policy folder: its path under policies/, or its resolved full path."""
    resolved = folder.resolve()
    return resolved.relative_to(POLICIES).as_posix() if resolved.is_relative_to(POLICIES) else str(resolved)


def read_policy(folder: Path) -> dict[str, Any]:
    evaluation = folder / "eval.json"
    return {
        "policy": json.loads((folder / "policy.json").read_text()),
        "eval": json.loads(evaluation.read_text()) if evaluation.exists() else None,
    }


def load_policies() -> Policies:
    """Every folder under policies/ with a policy.json (a study's folders elsewhere: reproduction_page adds them)."""
    folders = {policy_key(p.parent): p.parent for p in POLICIES.glob("**/policy.json")}
    return {key: read_policy(folders[key]) for key in sorted(folders)}
