"""Every test the README names as holding a promise exists (a renamed or deleted test leaves a promise unheld)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_test_the_readme_names_exists():
    text = (ROOT / "README.md").read_text()
    named = []
    for cell in re.findall(r"\| ([^|]*`[^|]*\.py[^|]*) \|\n", text):
        current = None
        for ref in re.findall(r"`([^`]+)`", cell):
            path, _, name = ref.partition("::")
            is_test_file = re.fullmatch(r"(tests|ros_ws/src/\w+/test)/\w+\.py", path) is not None
            if is_test_file:
                assert (ROOT / path).is_file(), path
                current = path
            if name and (is_test_file or not path) and current:
                named.append((current, name))
    assert len(named) > 10
    for path, name in named:
        assert re.search(rf"^def {re.escape(name)}\(", (ROOT / path).read_text(), re.M), f"{path}::{name}"
