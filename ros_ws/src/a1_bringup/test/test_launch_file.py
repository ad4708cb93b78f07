"""The launch file offers the graph options a1-stack has (launch is not installable here, so the file is read,
not run): a user of `ros2 launch` gets the same recording, composition, namespace and live saliency."""

from __future__ import annotations

import ast
from pathlib import Path

LAUNCH = Path(__file__).resolve().parents[1] / "launch/a1_stack.launch.py"
# a1-stack's graph options, each a launch argument of the same name (the rest are a1-stack's own: scenario, mode,
# duration and seed are parameter-file settings; log dir and startup wait are how a1-stack runs processes)
GRAPH_OPTIONS = {"config", "policy", "record", "compose", "namespace", "live_saliency"}


def _declared_arguments() -> set[str]:
    tree = ast.parse(LAUNCH.read_text())
    return {
        node.args[0].value
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and getattr(node.func, "id", None) == "DeclareLaunchArgument"
        and node.args
        and isinstance(node.args[0], ast.Constant)
    }


def _stack_options() -> set[str]:
    from a1_bringup import stack

    tree = ast.parse(Path(stack.__file__).read_text())
    options = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "add_argument" and node.args:
            first = node.args[0]
            if isinstance(first, ast.Constant) and isinstance(first.value, str):
                options.add(first.value.lstrip("-").replace("-", "_"))
    return options


def test_the_launch_file_declares_each_graph_option_of_a1_stack():
    declared, options = _declared_arguments(), _stack_options()
    assert options >= GRAPH_OPTIONS, sorted(GRAPH_OPTIONS - options)  # the list names real flags
    missing = GRAPH_OPTIONS - declared
    assert not missing, f"{LAUNCH.name} lacks {sorted(missing)}"
