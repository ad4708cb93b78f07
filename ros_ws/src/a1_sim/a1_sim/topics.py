"""Topic names and types of the stack: what users script against (no ROS imports)."""

from __future__ import annotations

TOPICS = {
    "joint_states": "/a1/joint_states",
    "imu": "/a1/imu",
    "foot_contacts": "/a1/foot_contacts",
    "odom": "/a1/odom",
    "sensor_samples": "/a1/sensor_samples",
    "ground_truth_odom": "/a1/ground_truth/odom",
    "ground_truth_feet": "/a1/ground_truth/feet",
    "joint_targets": "/a1/joint_targets",
    "policy_step": "/a1/policy_step",
    "episode": "/a1/sim/episode_start",
    "clock": "/clock",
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
    "policy_step": "a1_msgs/msg/PolicyStep",
    "episode": "std_msgs/msg/Header",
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
LATCHED_TOPICS = ("joint_targets", "policy_step", "episode")  # besides the feedback states


def feedback_topic(name: str) -> str:
    return f"/a1/feedback/{name}"
