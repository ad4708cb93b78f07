"""Topic names and types of the stack: what users script against (no ROS imports).

Names are relative (`a1/joint_states`), so a node's namespace moves the whole graph: in the root
namespace they resolve to `/a1/joint_states`, under `-r __ns:=/robot2` to `/robot2/a1/joint_states`, and
two robots run side by side on one domain. `/clock` stays global, as ROS time requires.
"""

from __future__ import annotations

TOPICS = {
    "joint_states": "a1/joint_states",
    "imu": "a1/imu",
    "foot_contacts": "a1/foot_contacts",
    "odom": "a1/odom",
    "sensor_samples": "a1/sensor_samples",
    "ground_truth_odom": "a1/ground_truth/odom",
    "ground_truth_feet": "a1/ground_truth/feet",
    "joint_targets": "a1/joint_targets",
    "feedback_states": "a1/feedback_states",  # all of a sample's states in one message, for the policy node
    "policy_step": "a1/policy_step",
    "episode": "a1/sim/episode_start",
    "estimator_config": "a1/estimator/config",
    "saliency": "a1/saliency",
    "tf": "tf",
    "tf_static": "tf_static",
    "robot_description": "robot_description",
    "clock": "/clock",
}


# the stack's node names (relative, so they move with the namespace as the topics do); a node that waits for the
# recorder or the live saliency node before its first output waits for a subscriber of that name, so a
# `ros2 topic echo` that matched first does not stand in for it
NODE_NAMES = {
    "sim": "a1_sim",
    "estimator": "a1_estimator",
    "policy": "a1_policy",
    "saliency": "a1_saliency_live",
    "recorder": "a1_recorder",
}


TOPIC_TYPES = {
    "joint_states": "sensor_msgs/msg/JointState",
    "imu": "sensor_msgs/msg/Imu",
    "foot_contacts": "a1_msgs/msg/FootContacts",
    "odom": "nav_msgs/msg/Odometry",
    "sensor_samples": "a1_msgs/msg/SensorSamples",
    "ground_truth_odom": "nav_msgs/msg/Odometry",
    "ground_truth_feet": "a1_msgs/msg/GroundTruthFeet",
    "joint_targets": "a1_msgs/msg/JointTargets",
    "feedback_states": "a1_msgs/msg/FeedbackStates",
    "policy_step": "a1_msgs/msg/PolicyStep",
    "episode": "std_msgs/msg/Header",
    "estimator_config": "std_msgs/msg/String",
    "saliency": "a1_msgs/msg/StateImportance",
    "tf": "tf2_msgs/msg/TFMessage",
    "tf_static": "tf2_msgs/msg/TFMessage",
    "robot_description": "std_msgs/msg/String",
    "clock": "rosgraph_msgs/msg/Clock",
}
SENSOR_TOPICS = (
    "joint_states",
    "imu",
    "foot_contacts",
    "odom",
    "sensor_samples",
    "ground_truth_odom",
    "ground_truth_feet",
)
# besides the per-state feedback topics
LATCHED_TOPICS = ("joint_targets", "feedback_states", "episode", "estimator_config", "tf_static", "robot_description")


def feedback_topic(name: str) -> str:
    return f"a1/feedback/{name}"


def in_namespace(name: str, namespace: str = "/") -> str:
    """A stack topic's full name for a node in `namespace` (absolute names, such as /clock, stay)."""
    if name.startswith("/"):
        return name
    return f"{namespace.rstrip('/')}/{name}"


def bag_namespace(topic_names) -> str:
    """The namespace a bag's stack topics were recorded under ("/" for the root), found from where its
    policy steps or joint states live; ValueError when the bag holds several robots."""
    anchors = (TOPICS["policy_step"], TOPICS["joint_states"], TOPICS["joint_targets"])
    found = {name[: -len(anchor)] or "/" for name in topic_names for anchor in anchors if name.endswith("/" + anchor)}
    found = {ns if ns == "/" else ns.rstrip("/") for ns in found}
    if len(found) > 1:
        raise ValueError(f"the bag holds the topics of several robots (namespaces {', '.join(sorted(found))})")
    return found.pop() if found else "/"
