"""ros2 launch a1_bringup a1_stack.launch.py config:=PARAMS.yaml policy:=DIR [record:=BAG_DIR] [compose:=true]
    [namespace:=robot2] [live_saliency:=true]

The same graph `a1-stack run` starts, for users with a full ROS 2 install (launch, launch_ros).
compose:=true runs the estimator and the policy node in one process (control_node), like --compose;
live_saliency:=true adds the node that publishes each step's integrated-gradients importance on a1/saliency,
like --live-saliency.
"""

import os
from pathlib import Path

import yaml
from a1_bringup.stack import (
    VALID_NODE_NAME,
    ConfigError,
    check_control_rate,
    configure_estimator_from_policy,
    node_key,
    validate_sim,
)
from a1_core.topics import NODE_NAMES
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.conditions import IfCondition, UnlessCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

RECORDER_STOP_DRAIN_S = 4.5  # more than the live saliency node's 4 s of working off its queue
RECORDER_SIGTERM_TIMEOUT_S = 10  # the drain, then closing the bag


def _estimator_settings(context) -> dict:
    """The estimator's settings from the policy's checkpoint (its one owner); a parameter file that
    contradicts them stops the launch with both values named."""
    config_path = Path(LaunchConfiguration("config").perform(context))
    nodes = {node_key(k): v for k, v in (yaml.safe_load(config_path.read_text()) or {}).items()}
    params = nodes.get(NODE_NAMES["estimator"], {}).get("ros__parameters", {})
    params = dict(params)
    policy_dir = Path(LaunchConfiguration("policy").perform(context)).expanduser().resolve()
    configure_estimator_from_policy(params, policy_dir, config_path)
    sim = validate_sim(nodes.get(NODE_NAMES["sim"], {}).get("ros__parameters", {}), config_path)
    check_control_rate(sim, params["control_rate_hz"], policy_dir, config_path)
    return {k: v for k, v in params.items() if k != "use_sim_time"}


def _control_nodes(context):
    config, policy, compose = (
        LaunchConfiguration("config"),
        LaunchConfiguration("policy"),
        LaunchConfiguration("compose"),
    )
    settings = _estimator_settings(context)
    record, by_hand = (LaunchConfiguration(n).perform(context) for n in ("record", "recorder_node"))
    if record and by_hand:
        raise ConfigError(
            "record:= launches the stack's own recorder and recorder_node:= waits for one you start: give only one"
        )
    if by_hand and not VALID_NODE_NAME.fullmatch(by_hand):
        raise ConfigError(f"recorder_node:={by_hand!r} is not a ROS node name; ros2 bag record's is rosbag2_recorder")
    # recording: the policy's first answer waits until the recorder takes its outputs (as a1-stack sets it)
    recording = bool(record or by_hand)
    waits = {"wait_for_recorder": recording, "recorder_node": _recorder_name()}
    live_saliency = _live_saliency()  # and the live saliency node its policy steps
    policy_params = {"policy": policy, **waits, "wait_for_saliency": live_saliency}
    return [
        _graph_node(
            package="a1_policy",
            executable="estimator_node",
            name=NODE_NAMES["estimator"],
            parameters=[config, settings, waits],
            condition=UnlessCondition(compose),
        ),
        _graph_node(
            package="a1_policy",
            executable="policy_node",
            name=NODE_NAMES["policy"],
            parameters=[config, policy_params],
            condition=UnlessCondition(compose),
        ),
        _graph_node(  # two nodes in one process: no `name` (it would rename both)
            package="a1_policy",
            executable="control_node",
            parameters=[config, policy_params, settings],
            condition=IfCondition(compose),
        ),
    ]


def _recorder_name() -> PythonExpression:
    """The recorder the nodes wait for by name: one started by hand (recorder_node:=, ros2 bag record's is
    rosbag2_recorder), else the one the launch starts."""
    return PythonExpression(["'", LaunchConfiguration("recorder_node"), "' or '", NODE_NAMES["recorder"], "'"])


def _waiting_for_a_recorder() -> PythonExpression:
    """Whether the nodes wait for a recorder: one is launched (record:=) or started by hand (recorder_node:=)."""
    return PythonExpression(
        ["'", LaunchConfiguration("record"), "' != '' or '", LaunchConfiguration("recorder_node"), "' != ''"]
    )


def _live_saliency() -> PythonExpression:
    """live_saliency as a bool parameter's value: its condition takes true, false, 1 and 0, a bool parameter only
    true and false (1 would reach the nodes as an integer, which they refuse)."""
    return PythonExpression(["'", LaunchConfiguration("live_saliency"), "'.lower() in ('true', '1')"])


def _graph_node(**kwargs) -> Node:
    """A node of the graph: in the launch's namespace, on that namespace's clock, its output on the screen."""
    return Node(output="screen", namespace=LaunchConfiguration("namespace"), remappings=_clock_remap(), **kwargs)


def _clock_remap() -> list:
    """Under a namespace each graph keeps its own simulated clock (/NS/clock), as a1-stack --namespace does."""
    namespace = LaunchConfiguration("namespace")  # robot2 or /robot2 alike
    bare = ["'", namespace, "'.strip('/')"]
    return [("/clock", PythonExpression(["'/' + ", *bare, " + '/clock' if ", *bare, " else '/clock'"]))]


def generate_launch_description() -> LaunchDescription:
    default_config = os.path.join(get_package_share_directory("a1_bringup"), "config", "stack_lockstep.yaml")
    config = LaunchConfiguration("config")
    record = LaunchConfiguration("record")
    recording = _waiting_for_a_recorder()
    # as a1-stack does: the sim waits for the estimator (and the recorder, when recording, and the live saliency
    # node, when it runs) before its first sample
    waits = {
        "wait_for_subscribers": PythonExpression(["2 if ", recording, " else 1"]),
        "wait_for_recorder": recording,
        "recorder_node": _recorder_name(),
        "wait_for_saliency": _live_saliency(),
    }
    sim = _graph_node(
        package="a1_sim",
        executable="sim_node",
        name=NODE_NAMES["sim"],
        parameters=[config, waits],
    )
    return LaunchDescription(
        [
            DeclareLaunchArgument("config", default_value=default_config, description="ROS 2 parameter file"),
            DeclareLaunchArgument("policy", description="policy folder (policy.json + policy.safetensors)"),
            DeclareLaunchArgument("record", default_value="", description="bag folder to record to (empty: none)"),
            DeclareLaunchArgument(
                "recorder_node",
                default_value="",
                description="launch no recorder; wait for one started by hand under this node name "
                "(ros2 bag record's: rosbag2_recorder)",
            ),
            DeclareLaunchArgument(
                "namespace", default_value="", description="namespace of the whole graph (e.g. robot2)"
            ),
            DeclareLaunchArgument(
                "compose", default_value="false", description="estimator and policy node in one process"
            ),
            DeclareLaunchArgument(
                "live_saliency",
                default_value="false",
                description="publish each control step's integrated-gradients importance on a1/saliency",
            ),
            _graph_node(
                package="a1_policy",
                executable="saliency_node",
                name=NODE_NAMES["saliency"],
                parameters=[
                    config,
                    {"policy": LaunchConfiguration("policy"), "wait_for_recorder": recording},
                    {"recorder_node": _recorder_name()},
                ],
                condition=IfCondition(LaunchConfiguration("live_saliency")),
            ),
            _graph_node(
                package="a1_bag_transport",
                executable="recorder_node",
                name=NODE_NAMES["recorder"],
                # launch signals every node at once: the recorder records on while the others finish (the live
                # saliency node works off its queue for up to 4 s), and gets longer than launch's usual 5 s
                # before SIGTERM, so that closing the bag comes after the drain
                parameters=[config, {"output": record, "stop_drain": RECORDER_STOP_DRAIN_S}],
                sigterm_timeout=str(RECORDER_SIGTERM_TIMEOUT_S),
                condition=IfCondition(PythonExpression(["'", record, "' != ''"])),
            ),
            OpaqueFunction(function=_control_nodes),
            sim,
            # the simulation ending (its `duration` reached) ends the launch, which stops every node cleanly
            RegisterEventHandler(OnProcessExit(target_action=sim, on_exit=[EmitEvent(event=Shutdown())])),
        ]
    )
