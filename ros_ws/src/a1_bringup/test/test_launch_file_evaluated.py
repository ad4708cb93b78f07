"""a1_stack.launch.py evaluated as `ros2 launch` would (ROS 2's launch is not installable here; stand-ins for the
parts it uses record what it builds): the estimator is configured from the policy, a parameter file that
contradicts the policy stops the launch naming both values, recording makes the simulator wait for the recorder,
a namespace moves every node and its clock, and composition runs the estimator and the policy in one process."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import launch_stand_ins as stand_ins
import pytest
import yaml
from a1_bringup.stack import ConfigError, node_key
from a1_policy.saliency_node import DRAIN_LIMIT_S  # before the stand-ins replace ament_index_python

PACKAGE = Path(__file__).resolve().parents[1]
LAUNCH = PACKAGE / "launch/a1_stack.launch.py"
CONFIG = PACKAGE / "config/stack_lockstep.yaml"
ROOT = PACKAGE.parents[2]
POLICY = ROOT / "policies/seeded/trot_full_1hz"  # a 1 s gait period and a 25 Hz filter: not the defaults


@pytest.fixture
def launch_file(monkeypatch):
    stand_ins.install(str(PACKAGE), lambda name, module: monkeypatch.setitem(sys.modules, name, module))
    spec = importlib.util.spec_from_file_location("a1_stack_launch", LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _graph(launch_file, config: Path = CONFIG, **arguments: str) -> dict[str, dict]:
    """Each node the launch would start under `arguments`: its package, executable, namespace, remappings and
    merged parameters, every substitution performed."""
    declared = launch_file.generate_launch_description().entities
    context = stand_ins.launch_context(declared, {"config": str(config), "policy": str(POLICY), **arguments})
    entities = []
    for entity in declared:
        entities += entity.function(context) if isinstance(entity, stand_ins.OpaqueFunction) else [entity]
    nodes = {}
    for node in (e for e in entities if isinstance(e, stand_ins.Node)):
        kwargs = node.kwargs
        if "condition" in kwargs and not kwargs["condition"].holds(context):
            continue
        parameters: dict = {}
        for entry in kwargs.get("parameters", []):
            if isinstance(entry, dict):
                parameters |= {k: stand_ins.parameter_value(v, context) for k, v in entry.items()}
                continue
            performed = stand_ins.perform(entry, context)  # a parameter file: the node's own section
            sections = {node_key(k): v for k, v in yaml.safe_load(Path(performed).read_text()).items()}
            parameters |= sections.get(kwargs.get("name") or "", {}).get("ros__parameters", {})
        name = kwargs.get("name") or kwargs["executable"]
        nodes[name] = {
            "executable": kwargs["executable"],
            "namespace": stand_ins.perform(kwargs["namespace"], context),
            "remappings": [tuple(stand_ins.perform(part, context) for part in r) for r in kwargs["remappings"]],
            "parameters": parameters,
            "sigterm_timeout": kwargs["sigterm_timeout"],
        }
    return nodes


def test_the_estimator_takes_its_settings_from_the_policy(launch_file):
    trained = json.loads((POLICY / "policy.json").read_text())["estimator"]
    nodes = _graph(launch_file)
    assert set(nodes) == {"a1_sim", "a1_estimator", "a1_policy"}
    estimator = nodes["a1_estimator"]["parameters"]
    assert estimator["gait_period"] == trained["gait_period"] == 1.0
    assert estimator["filter_rate_hz"] == trained["rate_hz"] == 25.0  # the policy's legacy name for the rate
    assert nodes["a1_policy"]["parameters"]["policy"] == str(POLICY)


def test_a_parameter_file_that_contradicts_the_policy_stops_the_launch_naming_both(launch_file, tmp_path, capsys):
    config = {node_key(k): v for k, v in yaml.safe_load(CONFIG.read_text()).items()}
    config["a1_estimator"]["ros__parameters"]["gait_period"] = 0.3
    edited = tmp_path / "stack.yaml"
    edited.write_text(yaml.safe_dump(config))
    with pytest.raises(ConfigError) as stop:
        _graph(launch_file, edited)
    assert stop.value.code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "a1_estimator.gait_period is 0.3 but" in line and "was trained with 1.0" in line


def test_recording_makes_the_simulator_wait_for_the_recorder(launch_file, tmp_path):
    quiet, recording = _graph(launch_file), _graph(launch_file, record=str(tmp_path / "bag"))
    assert "a1_recorder" not in quiet and recording["a1_recorder"]["parameters"]["output"] == str(tmp_path / "bag")
    sim_quiet, sim_recording = quiet["a1_sim"]["parameters"], recording["a1_sim"]["parameters"]
    assert (sim_quiet["wait_for_subscribers"], sim_quiet["wait_for_recorder"]) == (1, False)
    assert (sim_recording["wait_for_subscribers"], sim_recording["wait_for_recorder"]) == (2, True)
    assert recording["a1_policy"]["parameters"]["wait_for_recorder"] is True
    assert quiet["a1_estimator"]["parameters"]["wait_for_recorder"] is False


def test_the_recorder_outlasts_the_nodes_launch_stops_with_it(launch_file, tmp_path):
    """ros2 launch signals every node at once: the recorder records on while the live saliency node works off its
    queue (at most DRAIN_LIMIT_S), and launch waits for it longer than that before sending SIGTERM."""
    recorder = _graph(launch_file, record=str(tmp_path / "bag"), live_saliency="true")["a1_recorder"]
    drain = recorder["parameters"]["stop_drain"]
    assert DRAIN_LIMIT_S < drain < recorder["sigterm_timeout"] - 1.0


def test_live_saliency_makes_the_simulator_wait_for_its_node(launch_file, tmp_path):
    """The saliency node loads torch and the policy: a short lockstep run that did not wait for it was over before
    it subscribed, and recorded no importance at all."""
    quiet, live = _graph(launch_file), _graph(launch_file, live_saliency="true")
    assert quiet["a1_sim"]["parameters"]["wait_for_saliency"] is False
    assert live["a1_sim"]["parameters"]["wait_for_saliency"] is True and "a1_saliency_live" in live
    # the policy's first answer waits until the saliency node's subscription matched its policy steps
    assert quiet["a1_policy"]["parameters"]["wait_for_saliency"] is False
    assert live["a1_policy"]["parameters"]["wait_for_saliency"] is True
    for spelling, on in (("1", True), ("0", False), ("True", True)):  # what the node's condition also accepts
        nodes = _graph(launch_file, live_saliency=spelling)
        assert nodes["a1_sim"]["parameters"]["wait_for_saliency"] is on, spelling
        assert nodes["a1_policy"]["parameters"]["wait_for_saliency"] is on, spelling
        assert ("a1_saliency_live" in nodes) is on, spelling
    # and, recording, the saliency node takes policy steps only once the recorder takes its importance
    recorded = _graph(launch_file, live_saliency="true", record=str(tmp_path / "bag"))["a1_saliency_live"]
    assert live["a1_saliency_live"]["parameters"]["wait_for_recorder"] is False
    assert recorded["parameters"]["wait_for_recorder"] is True


def test_a_namespace_moves_every_node_and_its_clock(launch_file):
    for namespace, clock in (("", "/clock"), ("robot2", "/robot2/clock"), ("/robot2", "/robot2/clock")):
        nodes = _graph(launch_file, namespace=namespace, live_saliency="true", record="/tmp/never_written")
        assert "a1_saliency_live" in nodes and "a1_recorder" in nodes
        for name, node in nodes.items():
            assert node["namespace"] == namespace, name
            assert node["remappings"] == [("/clock", clock)], name


def test_composition_runs_the_estimator_and_the_policy_in_one_process(launch_file):
    nodes = _graph(launch_file, compose="true")
    assert set(nodes) == {"a1_sim", "control_node"}
    control = nodes["control_node"]["parameters"]
    assert control["gait_period"] == 1.0 and control["policy"] == str(POLICY)


def test_the_policy_is_a_required_argument_and_the_defaults_are_the_lockstep_graph(launch_file):
    with pytest.raises(RuntimeError, match="missing required argument 'policy'"):
        stand_ins.launch_context(launch_file.generate_launch_description().entities, {})
    context = stand_ins.launch_context(launch_file.generate_launch_description().entities, {"policy": str(POLICY)})
    assert Path(context["config"]).name == "stack_lockstep.yaml"
    assert (context["record"], context["namespace"], context["compose"], context["live_saliency"]) == (
        "",
        "",
        "false",
        "false",
    )


def test_a_recorder_started_by_hand_is_waited_for_by_its_name_and_none_is_launched(launch_file, tmp_path):
    """recorder_node:=rosbag2_recorder (ros2 bag record's node), as a1-stack's --recorder-node: every node waits
    for that recorder, and the launch starts none of its own."""
    nodes = _graph(launch_file, recorder_node="rosbag2_recorder", live_saliency="true")
    assert "a1_recorder" not in nodes
    for name in ("a1_sim", "a1_estimator", "a1_policy", "a1_saliency_live"):
        params = nodes[name]["parameters"]
        assert (params["recorder_node"], params["wait_for_recorder"]) == ("rosbag2_recorder", True), name
    assert nodes["a1_sim"]["parameters"]["wait_for_subscribers"] == 2
    quiet = _graph(launch_file)  # the stack's own recorder's name otherwise, and no wait
    assert quiet["a1_sim"]["parameters"]["recorder_node"] == "a1_recorder"
    assert quiet["a1_sim"]["parameters"]["wait_for_recorder"] is False


def test_a_recorder_started_by_hand_and_one_launched_together_stop_the_launch(launch_file, tmp_path, capsys):
    with pytest.raises(ConfigError):
        _graph(launch_file, recorder_node="rosbag2_recorder", record=str(tmp_path / "bag"))
    err = capsys.readouterr().err
    assert "record:=" in err and "recorder_node:=" in err and len(err.strip().splitlines()) == 1, err
