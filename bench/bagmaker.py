"""A bag written without ROS from a non-ROS rollout: policy steps, ground truth and joint states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from a1_bag.bagfile import BagWriter, qos_profile
from a1_core import convention as cv
from a1_core.controller import PolicyController
from a1_core.rotations import quat_to_matrix
from a1_core.typestore import typestore
from a1_sim.config import SimConfig
from a1_sim.rollout import rollout


def write_rollout_bag(policy: Path, out: Path, steps: int) -> None:
    controller = PolicyController.load(policy)
    record = rollout(controller, SimConfig(seed=0), duration=steps / 25.0)
    ts = typestore()
    T = ts.types
    writer = BagWriter(out)
    for topic, type_name, reliable in (
        ("/a1/policy_step", "a1_msgs/msg/PolicyStep", True),  # the stack's offers: policy steps stream reliably,
        ("/a1/ground_truth/odom", "nav_msgs/msg/Odometry", False),  # the simulator's topics are sensor data
        ("/a1/ground_truth/feet", "a1_msgs/msg/GroundTruthFeet", False),
        ("/a1/joint_states", "sensor_msgs/msg/JointState", False),
    ):
        # as a recorder sees a publisher through discovery, which tells neither history nor depth
        offer = {**qos_profile(reliable, transient_local=False, depth=0), "history": "unknown"}
        writer.add_topic(topic, type_name, [offer])
    labels = [e.label for e in controller.layout.entries]
    sizes = np.array([e.stop - e.start for e in controller.layout.entries], dtype=np.uint32)

    def header(ns: int):
        return T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id="odom"
        )

    vec, point = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Point"]
    for k in range(len(record.observations)):
        ns = k * 40_000_000
        step = T["a1_msgs/msg/PolicyStep"](
            header=header(ns),
            step=k,
            layout_names=labels,
            layout_sizes=sizes,
            observation=record.observations[k],
            network_output=record.network_outputs[k],
            action=record.actions[k],
            joint_targets=record.joint_targets[k],
            safe_hold=False,
        )
        writer.write("/a1/policy_step", bytes(ts.serialize_cdr(step, "a1_msgs/msg/PolicyStep")), ns)
        truth = record.truths[k]
        rot_t = quat_to_matrix(truth.base_orientation).T
        lin, ang = rot_t @ truth.base_linear_velocity, rot_t @ truth.base_angular_velocity
        pose = T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](
                position=point(*truth.base_position),
                orientation=T["geometry_msgs/msg/Quaternion"](*truth.base_orientation),
            ),
            covariance=np.zeros(36),
        )
        twist = T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=vec(*lin), angular=vec(*ang)), covariance=np.zeros(36)
        )
        odom = T["nav_msgs/msg/Odometry"](header=header(ns), child_frame_id="base_link", pose=pose, twist=twist)
        writer.write("/a1/ground_truth/odom", bytes(ts.serialize_cdr(odom, "nav_msgs/msg/Odometry")), ns)
        feet = T["a1_msgs/msg/GroundTruthFeet"](
            header=header(ns),
            leg_names=list(cv.LEG_NAMES),
            position=[point(*p) for p in truth.foot_positions],
            in_contact=np.asarray(truth.foot_contacts, dtype=bool),
            body_ground_contact=truth.body_ground_contact,
            contact_links=list(truth.contact_links),
        )
        writer.write("/a1/ground_truth/feet", bytes(ts.serialize_cdr(feet, "a1_msgs/msg/GroundTruthFeet")), ns)
        torque = record.joint_torques[k - 1] if k else np.zeros(12)
        joints = T["sensor_msgs/msg/JointState"](
            header=header(ns), name=list(cv.JOINT_NAMES), position=np.zeros(12), velocity=np.zeros(12), effort=torque
        )
        writer.write("/a1/joint_states", bytes(ts.serialize_cdr(joints, "sensor_msgs/msg/JointState")), ns)
    writer.close()
