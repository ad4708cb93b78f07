"""Run checks in a fresh interpreter where one registry module carries one extra entry: proof that adding an entry
to a registry (feedback states, tasks) is all a new one needs, without touching the module on disk."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "ros_ws/src"

_PRELUDE = """
import sys, types
source = open({path!r}).read()
assert source.count({anchor!r}) == 1, "the registry's anchor line moved"
module = types.ModuleType({module!r})
module.__file__ = {path!r}
sys.modules[{module!r}] = module
exec(compile(source.replace({anchor!r}, {entry!r} + {anchor!r}), {path!r}, "exec"), module.__dict__)
"""


def run_with_entry(module: str, anchor: str, entry: str, checks: str) -> None:
    """`checks` (Python source) run after `module` is loaded with `entry` inserted before the line `anchor`; they
    must print "ok" last."""
    path = SRC / module.split(".")[0] / Path(*module.split("."))
    code = _PRELUDE.format(path=str(path.with_suffix(".py")), module=module, anchor=anchor, entry=entry) + checks
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip().endswith("ok")
