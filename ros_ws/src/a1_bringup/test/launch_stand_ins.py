"""Stand-ins for the parts of ROS 2's `launch` and `launch_ros` that a1_stack.launch.py uses (neither is installable
from PyPI), recording what the file builds so a test can evaluate it as `ros2 launch` would: substitutions are
performed against a context of launch arguments, OpaqueFunctions are called with it, conditions are evaluated."""

from __future__ import annotations

import types
from typing import Any


def perform(value: Any, context: dict[str, str]) -> Any:
    """A substitution (or a list of them, concatenated) as its text; anything else unchanged."""
    if isinstance(value, list) and value and all(isinstance(v, (str, Substitution)) for v in value):
        return "".join(perform(v, context) for v in value)
    if isinstance(value, Substitution):
        return value.perform(context)
    if isinstance(value, dict):
        return {k: perform(v, context) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(perform(v, context) for v in value)
    return value


class Substitution:
    def perform(self, context: dict[str, str]) -> str:
        raise NotImplementedError


class LaunchConfiguration(Substitution):
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: dict[str, str]) -> str:
        return context[self.name]


class PythonExpression(Substitution):
    def __init__(self, parts: list) -> None:
        self.parts = parts

    def perform(self, context: dict[str, str]) -> str:
        return str(eval(perform(self.parts, context)))  # noqa: S307 - launch_ros evaluates it the same way


class Action:
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


class Condition:
    def __init__(self, predicate: Any) -> None:
        self.predicate = predicate

    def holds(self, context: dict[str, str]) -> bool:
        text = str(perform(self.predicate, context)).strip().lower()
        return text in ("true", "1") if self.expected else text not in ("true", "1")


class IfCondition(Condition):
    expected = True


class UnlessCondition(Condition):
    expected = False


class DeclareLaunchArgument(Action):
    def __init__(self, name: str, default_value: str | None = None, description: str = "") -> None:
        super().__init__(name)
        self.name, self.default_value, self.description = name, default_value, description


class Node(Action):
    """launch_ros.actions.Node's keywords, so a misspelt one fails as it would there."""

    def __init__(
        self,
        *,
        executable: str,
        package: str | None = None,
        name: str | None = None,
        namespace: Any = None,
        parameters: list | None = None,
        remappings: list | None = None,
        output: str = "log",
        condition: Condition | None = None,
        sigterm_timeout: str = "5",  # launch's ExecuteLocal: seconds from SIGINT to SIGTERM at shutdown
    ) -> None:
        super().__init__()
        self.kwargs = {"executable": executable, "package": package, "name": name, "namespace": namespace}
        self.kwargs |= {"parameters": parameters or [], "remappings": remappings or [], "output": output}
        self.kwargs |= {"condition": condition} if condition is not None else {}
        self.kwargs |= {"sigterm_timeout": float(sigterm_timeout)}


def parameter_value(value: Any, context: dict[str, str]) -> Any:
    """A node parameter as launch_ros passes it: a substitution is performed and its text read as YAML (so "2" is
    the integer 2 and "True" the boolean), anything else as given."""
    import yaml

    if isinstance(value, Substitution) or (isinstance(value, list) and any(isinstance(v, Substitution) for v in value)):
        return yaml.safe_load(perform(value, context))
    return value


def launch_context(entities: list, arguments: dict[str, str]) -> dict[str, str]:
    """The launch arguments as `ros2 launch` resolves them: each declared default, overridden by the given ones; a
    declared argument without a default that is not given is an error, as there."""
    context = {}
    for entity in entities:
        if isinstance(entity, DeclareLaunchArgument):
            if entity.name in arguments:
                context[entity.name] = arguments[entity.name]
            elif entity.default_value is not None:
                context[entity.name] = entity.default_value
            else:
                raise RuntimeError(f"Included launch description missing required argument '{entity.name}'")
    unknown = set(arguments) - set(context)
    if unknown:
        raise RuntimeError(f"unknown launch arguments {sorted(unknown)}")
    return context


class OpaqueFunction(Action):
    def __init__(self, function: Any) -> None:
        super().__init__()
        self.function = function


class LaunchDescription(Action):
    def __init__(self, entities: list) -> None:
        super().__init__()
        self.entities = entities


def install(share_directory: str, setitem: Any) -> None:
    """Put the stand-ins under launch's and launch_ros's module names, through `setitem(name, module)` (pytest's
    monkeypatch.setitem on sys.modules, which takes them out again after the test)."""
    modules = {
        "launch": {"LaunchDescription": LaunchDescription},
        "launch.actions": {
            "DeclareLaunchArgument": DeclareLaunchArgument,
            "EmitEvent": type("EmitEvent", (Action,), {}),
            "OpaqueFunction": OpaqueFunction,
            "RegisterEventHandler": type("RegisterEventHandler", (Action,), {}),
        },
        "launch.conditions": {"IfCondition": IfCondition, "UnlessCondition": UnlessCondition},
        "launch.event_handlers": {"OnProcessExit": type("OnProcessExit", (Action,), {})},
        "launch.events": {"Shutdown": type("Shutdown", (Action,), {})},
        "launch.substitutions": {"LaunchConfiguration": LaunchConfiguration, "PythonExpression": PythonExpression},
        "launch_ros": {},
        "launch_ros.actions": {"Node": Node},
        "ament_index_python.packages": {"get_package_share_directory": lambda package: share_directory},
    }
    for name, attributes in modules.items():
        module = types.ModuleType(name)
        module.__dict__.update(attributes)
        setitem(name, module)
