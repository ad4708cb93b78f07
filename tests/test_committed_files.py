"""Every file under the folders a checkout must carry is one git can commit.

CI runs on a copy of what is committed, so a page's source file that `.gitignore` hides (the `runs/` pattern
once hid docs/snapshot_averaging's per-run results) passes here and fails there.
"""

import shutil
import subprocess

import pytest
from graph_helpers import ROOT

CARRIED = ["docs", "policies", "studies", "experiments", "training", "scripts", "ros_ws/src", "tests"]
CACHES = ("__pycache__", ".pytest_cache", ".ruff_cache", ".mypy_cache")


def ignored_files(folders: list[str]) -> list[str]:
    """Files under the folders that exist here but that `.gitignore` keeps out of a commit."""
    listed = subprocess.run(
        ["git", "ls-files", "--others", "--ignored", "--exclude-standard", "--", *folders],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    return [p for p in listed if not any(c in p.split("/") for c in CACHES) and not p.endswith(".pyc")]


@pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(), reason="not a git checkout")
def test_no_carried_file_is_hidden_by_gitignore():
    hidden = ignored_files(CARRIED)
    assert not hidden, f"ignored by .gitignore, so CI never sees them (rename or unignore): {hidden[:10]}"
