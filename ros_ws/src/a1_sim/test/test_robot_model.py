"""The simulated robot is the one its URDF describes: inertia, self-collision, contact forces."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from a1_core import convention as cv
from a1_core.poses import InitialPose
from a1_core.rotations import quat_to_matrix
from a1_sim.simulator import A1_URDF


def _rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def urdf_inertials() -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """Per link: mass, centre of mass and inertia tensor about it, in the link frame, from the URDF."""
    out = {}
    for link in ET.parse(A1_URDF).getroot().findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        origin = inertial.find("origin")
        attrib = {} if origin is None else origin.attrib
        xyz = np.array([float(v) for v in attrib.get("xyz", "0 0 0").split()])
        rot = _rpy_matrix(*[float(v) for v in attrib.get("rpy", "0 0 0").split()])
        i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        tensor = np.array(
            [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]]
        )
        out[link.get("name")] = (float(inertial.find("mass").get("value")), xyz, rot @ tensor @ rot.T)
    return out


def test_every_link_has_the_urdf_mass_and_inertia_tensor(make_sim):
    sim = make_sim()
    c, robot = sim._client, sim.robot
    expected = urdf_inertials()
    links = [-1, *range(c.getNumJoints(robot))]
    assert len(links) == len(expected) == 22
    for link in links:
        name = "trunk" if link == -1 else c.getJointInfo(robot, link)[12].decode()
        mass, com, tensor = expected[name]
        info = c.getDynamicsInfo(robot, link)
        rot = quat_to_matrix(np.asarray(info[4]))
        simulated = rot @ np.diag(info[2]) @ rot.T  # PyBullet keeps the principal axes and moments
        assert info[0] == pytest.approx(mass, rel=1e-9), name
        np.testing.assert_allclose(info[3], com, atol=1e-9, err_msg=name)
        np.testing.assert_allclose(simulated, tensor, rtol=0, atol=1e-6 * np.abs(tensor).max(), err_msg=name)


def test_the_readme_quotes_how_far_off_the_trunk_pitch_inertia_is_without_the_files():
    """What loading without URDF_USE_INERTIA_FROM_FILE would give: PyBullet derives the inertia from the collision
    boxes, and the README says by how much the trunk's pitch moment falls short."""
    from pathlib import Path

    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    client = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        robot = client.loadURDF(str(A1_URDF), [0, 0, 0.5])
        derived = client.getDynamicsInfo(robot, -1)[2]  # principal moments, the trunk's axes (x, y, z)
    finally:
        client.disconnect()
    urdf = np.diag(urdf_inertials()["trunk"][2])
    short = 1.0 - derived[1] / urdf[1]
    assert 0.3 < short < 0.5  # the URDF's axes are principal: the diagonal compares moment with moment
    readme = (Path(__file__).resolve().parents[4] / "README.md").read_text()
    assert f"trunk pitch inertia {100 * short:.0f}% low" in readme


def test_a_calf_driven_into_the_trunk_collides_with_it(make_sim):
    # weightless, high above the ground: the FL leg rolls inward and swings back and up, a target whose
    # foot lies inside the trunk
    sim = make_sim(settle_time=0.0)
    sim._client.setGravity(0, 0, 0)
    sim.reset(InitialPose(height=1.0))
    assert sim.self_contacts() == []
    target = cv.NOMINAL_POSE.copy()
    target[0:3] = -0.78, -2.6, 1.93
    for _ in range(25):
        sim.step(target)
    assert ("FL_toe", "trunk") in sim.self_contacts()
    assert sim.ground_truth().base_position[2] > 0.5  # nothing touched the ground: the contact is the robot's own
    # the trunk stopped the leg short of its target
    assert np.abs(sim.read_sensors().joint_position[0:3] - target[0:3]).max() > 0.05


def test_no_self_contact_in_any_key_pose_or_the_stand(make_sim):
    from a1_core.tasks import TASKS

    sim = make_sim(settle_time=0.0)
    poses = [InitialPose(height=1.0)] + [p for t in TASKS.values() for p in t.key_poses]
    for pose in poses:
        pose.height += 1.0
        sim.reset(pose)
        assert sim.self_contacts() == [], pose


def test_foot_force_counts_what_the_foot_stands_on_and_not_the_robot_itself(make_sim):
    """A contact of a foot with another body adds to that foot's force; one with the robot's own links (which
    PyBullet lists with either link first) does not."""
    sim = make_sim()
    sim.reset(InitialPose())
    fl, fr = sim._foot_links[0], sim._foot_links[1]
    x, y, z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)

    def point(body_b: int, link_a: int, normal: float, friction: float) -> tuple:
        return (0, sim.robot, body_b, link_a, -1, (0, 0, 0), (0, 0, 0), z, 0.0, normal, friction, x, 0.0, y)

    ground = sim.ground_ids[0]
    sim._contacts, sim._contacts_tick = (point(ground, fl, 30.0, 2.0), point(sim.robot, fr, 50.0, 0.0)), sim.tick
    forces = sim.read_sensors().foot_forces
    np.testing.assert_array_equal(forces[0], [2.0, 0.0, 30.0])
    np.testing.assert_array_equal(forces[1:], 0.0)


def test_foot_force_is_the_full_3d_contact_force(make_sim):
    """The foot-contact state uses |F| of the whole contact force (normal and both friction directions):
    on ground tilted against gravity the friction share is what holds the robot, so the feet's forces add
    up to the weight vector only when friction is counted."""
    sim = make_sim(settle_time=0.0)
    g = np.array([1.5, -1.0, -9.6])  # equivalent to standing on a slope of about 10 degrees
    sim._client.setGravity(*g)
    sim.reset(InitialPose())
    for _ in range(25):
        sim.step(cv.NOMINAL_POSE)
    forces = sim.read_sensors().foot_forces
    assert sim.ground_truth().foot_contacts.all()
    np.testing.assert_allclose(forces.sum(axis=0), -sim.total_mass * g, rtol=0, atol=0.05 * sim.total_mass * 9.81)
    assert abs(forces.sum(axis=0)[0]) > 10.0  # a lateral share the normal force alone would not have


@pytest.mark.parametrize("case", ["back", "left_side", "right_side"])
def test_recovery_test_poses_lie_as_named_and_the_settle_leaves_them_there(make_sim, case):
    from a1_core.tasks import get_task

    name, pose = get_task("recovery").evaluation_case(("back", "left_side", "right_side").index(case), "test")
    assert name == case
    sim = make_sim(settle_time=0.0)
    sim.reset(pose)
    placed = sim.ground_truth()
    c = sim._client
    lowest = min(c.getAABB(sim.robot, link)[0][2] for link in range(-1, c.getNumJoints(sim.robot)))
    assert -0.002 < lowest < 0.002  # resting on the ground, neither inside it nor dropped onto it
    rot = quat_to_matrix(placed.base_orientation)
    left_axis_up, top_axis_up = rot[2, 1], rot[2, 2]  # world z of the base's y (left) and z (top) axes
    expected = {"back": (0.0, -1.0), "left_side": (-1.0, 0.0), "right_side": (1.0, 0.0)}[case]
    np.testing.assert_allclose([left_axis_up, top_axis_up], expected, atol=0.01)

    # the default 50 ms settle a test episode starts from (at zero velocity, then under PD hold); the side poses
    # stand on the lower legs' toes and start to tip within it, as they do on a real floor
    settled = make_sim()
    settled.reset(pose)
    truth = settled.ground_truth()
    turned = np.degrees(np.arccos(np.clip((np.trace(rot.T @ quat_to_matrix(truth.base_orientation)) - 1) / 2, -1, 1)))
    assert turned < 1.0
    assert np.linalg.norm(truth.base_position - placed.base_position) < 0.01


def test_the_simulator_keeps_pybullets_own_prints_off_the_console():
    """PyBullet prints its build time and argv from C on import and connect; a node's console and log files carry only
    the node's lines. The first run shows the prints exist, so the second's silence is the simulator's doing."""
    import subprocess
    import sys

    raw = subprocess.run([sys.executable, "-c", "import pybullet"], capture_output=True, text=True, timeout=60)
    assert "pybullet build time" in raw.stdout + raw.stderr
    code = (
        "from a1_sim.config import SimConfig\n"
        "from a1_sim.simulator import A1Simulator\n"
        "sim = A1Simulator(SimConfig(seed=0))\n"
        "sim.reset()\n"
        "sim.close()\n"
    )
    quiet = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert quiet.returncode == 0, quiet.stderr
    assert quiet.stdout == "" and quiet.stderr == ""


@pytest.mark.parametrize("case", ["left_side", "right_side"])
def test_a_side_start_held_in_its_pose_tips_onto_the_back_in_about_half_a_second(make_sim, case):
    """The side key poses rest on the lower legs, the body 0.275 m up: the settle leaves them in place (above), but
    they leave it moving, and a policy that only held the pose would meet the ground on its back, as the README
    and the deviations table say."""
    from a1_core.tasks import get_task

    _, pose = get_task("recovery").evaluation_case(("back", "left_side", "right_side").index(case), "test")
    sim = make_sim()
    sim.reset(pose)
    truth = sim.ground_truth()
    gravity = quat_to_matrix(truth.base_orientation).T @ np.array([0.0, 0.0, -1.0])
    assert abs(gravity[1]) > 0.99  # on its side after the settle
    speed, turn = np.linalg.norm(truth.base_linear_velocity), np.linalg.norm(truth.base_angular_velocity)
    sim.set_target(pose.joints)
    start = sim.time
    while sim.time - start < 1.0:  # up to 1 s, tick by tick at the 1 kHz physics rate, the joints held at the pose
        sim.advance(1)
        gravity = quat_to_matrix(sim.ground_truth().base_orientation).T @ np.array([0.0, 0.0, -1.0])
        if gravity[2] > 0.99:  # gravity along the body's +z: lying on its back
            break
    assert 0.45 < sim.time - start <= 0.55
    root = Path(__file__).resolve().parents[4]
    readme = " ".join((root / "README.md").read_text().split())
    assert "held in their pose by PD alone, the side starts tip onto the back in about 0.5 s" in readme
    deviations = " ".join((root / "docs/deviations.md").read_text().split())
    assert 0.3 < speed < 0.4 and 0.5 < turn < 0.65
    assert "the side poses leave it moving at about 0.35 m/s and 0.6 rad/s" in deviations
