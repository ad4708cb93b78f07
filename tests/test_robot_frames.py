"""A robot tools can see: /tf and /tf_static describe every URDF link (REP 105: odom -> base_link -> links),
/robot_description is the URDF the simulator loads; chaining the recorded transforms lands on the simulator's
own foot positions."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from a1_bag.bagfile import deserialize, read_messages
from a1_core import convention as cv
from a1_core.rotations import quat_multiply, quat_to_matrix
from a1_sim.robot_frames import BASE_FRAME, ODOM_FRAME, RobotFrames, robot_description
from a1_sim.simulator import A1_URDF, A1Simulator

from tests.graph_helpers import LOCKSTEP_CONFIG, ros_env, stack_run, wobbly_policy


def _chain(transforms: dict[str, tuple[str, np.ndarray, np.ndarray]], frame: str) -> tuple[np.ndarray, np.ndarray]:
    """The pose of `frame` in odom, composing child-in-parent transforms up to the root."""
    position, rotation = np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])
    while frame != ODOM_FRAME:
        parent, translation, quaternion = transforms[frame]
        position = quat_to_matrix(quaternion) @ position + translation
        rotation = quat_multiply(quaternion, rotation)
        frame = parent
    return position, rotation


def test_the_frame_tree_reproduces_the_simulators_feet():
    sim = A1Simulator()
    try:
        sim.reset()
        rng = np.random.default_rng(0)
        for _ in range(10):
            sim.step(cv.NOMINAL_POSE + rng.uniform(-0.3, 0.3, 12))
        frames = RobotFrames(sim.joint_tree())
        links = sim.link_frames()
        base_position, base_orientation = links["trunk"]
        # the encoders' fixed layouts are the pairs each call returns, in its order
        assert [(t.parent, t.child) for t in frames.static(links)] == frames.static_pairs
        assert [(t.parent, t.child) for t in frames.dynamic(links, *links["trunk"])] == frames.dynamic_pairs
        tree = {t.child: (t.parent, t.translation, t.rotation) for t in frames.static(links)}
        tree |= {t.child: (t.parent, t.translation, t.rotation) for t in frames.dynamic(links, *links["trunk"])}
        assert tree[BASE_FRAME][0] == ODOM_FRAME and set(tree) >= set(links)  # every URDF link is in the tree
        truth = sim.ground_truth()
        for leg, toe in enumerate(cv.URDF_FOOT_LINKS):
            # 1e-7 m: PyBullet reports link states through single-precision paths
            np.testing.assert_allclose(_chain(tree, toe)[0], truth.foot_positions[leg], atol=1e-7)
        np.testing.assert_allclose(_chain(tree, "trunk")[0], base_position, atol=1e-12)
    finally:
        sim.close()


def test_the_robot_description_names_meshes_a_viewer_can_open():
    """RViz and Foxglove resolve a mesh only from a URI: every mesh is an existing file:// path, and apart from
    those attributes the text is the URDF PyBullet loads."""
    from urllib.parse import urlparse
    from urllib.request import url2pathname

    text = robot_description(A1_URDF)
    meshes = [m.get("filename") for m in ET.fromstring(text).iter("mesh")]
    assert meshes and all(name.startswith("file:///") for name in meshes)
    assert all(Path(url2pathname(urlparse(name).path)).is_file() for name in meshes)
    original = ET.fromstring(A1_URDF.read_text())
    for mesh in original.iter("mesh"):
        mesh.set("filename", (A1_URDF.parent / mesh.get("filename")).resolve().as_uri())
    assert ET.tostring(original) == ET.tostring(ET.fromstring(text))


def _pose(transform) -> tuple[np.ndarray, np.ndarray]:
    t, r = transform.translation, transform.rotation
    return np.array([t.x, t.y, t.z]), np.array([r.x, r.y, r.z, r.w])


@pytest.mark.slow
def test_a_recorded_bag_holds_the_robot_description_and_a_tf_tree_that_matches_the_truth(tmp_path):
    policy = wobbly_policy(tmp_path / "policy", scale=0.2)
    bag = tmp_path / "bag"
    result = stack_run(
        ros_env(tmp_path), str(LOCKSTEP_CONFIG), "--policy", str(policy), "--duration", "1", "--record", str(bag)
    )
    assert result.returncode == 0, result.stdout + result.stderr
    messages, _ = read_messages(bag)
    by_topic: dict[str, list] = {}
    for m in messages:
        by_topic.setdefault(m.topic, []).append((m, deserialize(m)))
    (description,) = [msg for _, msg in by_topic["/robot_description"]]
    assert description.data == robot_description(A1_URDF)
    urdf_links = {link.get("name") for link in ET.fromstring(description.data).iter("link")}
    (static,) = [msg for _, msg in by_topic["/tf_static"]]
    static_tree = {t.child_frame_id: t for t in static.transforms}
    dynamic = [msg for _, msg in by_topic["/tf"]]
    stamps = {(m.transforms[0].header.stamp.sec, m.transforms[0].header.stamp.nanosec) for m in dynamic}
    assert len(stamps) == 26  # one per control instant of the 1 s episode (and its start; lockstep may re-send one)
    feet = {(f.header.stamp.sec, f.header.stamp.nanosec): f for _, f in by_topic["/a1/ground_truth/feet"]}
    checked = 0
    for msg in dynamic:
        tree = {**static_tree, **{t.child_frame_id: t for t in msg.transforms}}
        assert urdf_links <= set(tree) and tree[BASE_FRAME].header.frame_id == ODOM_FRAME
        poses = {
            child: (
                t.header.frame_id,
                np.array([t.transform.translation.x, t.transform.translation.y, t.transform.translation.z]),
                np.array(
                    [t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w]
                ),
            )
            for child, t in tree.items()
        }
        stamp = msg.transforms[0].header.stamp
        truth = feet.get((stamp.sec, stamp.nanosec))
        if truth is None:
            continue
        for leg, toe in enumerate(cv.URDF_FOOT_LINKS):
            expected = truth.position[leg]
            np.testing.assert_allclose(_chain(poses, toe)[0], [expected.x, expected.y, expected.z], atol=1e-6)
        checked += 1
    assert checked >= 25
