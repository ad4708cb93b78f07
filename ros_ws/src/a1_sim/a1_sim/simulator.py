"""The A1 in PyBullet: 1 kHz joint PD under a low-passed target, sensors and ground truth.

No ROS here: the simulator node and the training environment both drive this class, so both
see the same physics tick for tick.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from a1_sim.quiet import quiet_fds

with quiet_fds():  # PyBullet prints its build time on import
    import pybullet
    import pybullet_data
    from pybullet_utils import bullet_client

from a1_core import convention as cv
from a1_core.filters import ButterworthLowPass
from a1_core.poses import InitialPose
from a1_core.rotations import (
    cross,
    quat_conjugate,
    quat_from_rpy,
    quat_multiply,
    quat_to_matrix,
    small_rotation,
    yaw_matrix,
    yaw_of,
)
from a1_core.sensors import GroundTruth, RawSensors

from a1_sim.config import SimConfig
from a1_sim.terrain import TERRAINS

GRAVITY = 9.81
A1_URDF = Path(pybullet_data.getDataPath()) / "a1" / "a1.urdf"
# The URDF's inertia tensors (PyBullet would otherwise derive them from the collision boxes: trunk pitch
# inertia 40% low), and self-collision between every pair of links except parent and child (and siblings under one
# leg link, `_exclude_adjacent_self_collisions`).
URDF_FLAGS = (
    pybullet.URDF_USE_INERTIA_FROM_FILE
    | pybullet.URDF_USE_SELF_COLLISION
    | pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
)


class A1Simulator:
    """One PyBullet world holding one A1. Create one per process or per environment worker."""

    def __init__(self, config: SimConfig | None = None, gui: bool = False) -> None:
        self.config = config or SimConfig()
        with quiet_fds():  # and "argv[0]=" on connecting
            self._client = bullet_client.BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        self.dt = 1.0 / self.config.physics_rate_hz
        self.kp = self.config.kp * self.config.kp_scale
        self.kd = self.config.kd
        self._noise_rng = np.random.default_rng(self.config.seed + 7919)
        self._build_world()

    def seed_noise(self, seed: int) -> None:
        """Restart the sensor-noise generator, so that what follows depends on `seed` alone (a resumed
        training epoch repeats the interrupted one)."""
        self._noise_rng = np.random.default_rng(seed + 7919)

    # ------------------------------------------------------------------ world
    def _build_world(self) -> None:
        c = self._client
        cfg = self.config
        c.resetSimulation()
        c.setGravity(0, 0, -GRAVITY)
        c.setTimeStep(self.dt)
        c.setPhysicsEngineParameter(numSolverIterations=cfg.solver_iterations, deterministicOverlappingPairs=1)
        terrain_rng = np.random.default_rng(cfg.seed)
        terrain = TERRAINS[cfg.scenario]  # SimConfig admits only registered names
        self.ground_ids = terrain.build(c, terrain_rng, cfg)
        for _ in range(int(round(terrain.settle_s / self.dt))):
            c.stepSimulation()
        self._ground_set = frozenset(self.ground_ids)
        self.robot = c.loadURDF(str(A1_URDF), [0, 0, 0.5], useFixedBase=False, flags=URDF_FLAGS)
        self._exclude_adjacent_self_collisions()
        names = {c.getJointInfo(self.robot, j)[1].decode(): j for j in range(c.getNumJoints(self.robot))}
        links = {c.getJointInfo(self.robot, j)[12].decode(): j for j in range(c.getNumJoints(self.robot))}
        self._link_names = {index: name for name, index in links.items()}
        self._link_names[-1] = "trunk"
        self._urdf_joint_ids = [names[n] for n in cv.URDF_JOINT_NAMES]
        self._foot_links = [links[n] for n in cv.URDF_FOOT_LINKS]  # canonical leg order
        self._foot_index = {link: i for i, link in enumerate(self._foot_links)}
        c.setJointMotorControlArray(
            self.robot, self._urdf_joint_ids, pybullet.VELOCITY_CONTROL, forces=[0.0] * cv.NUM_JOINTS
        )
        for link in [-1, *range(c.getNumJoints(self.robot))]:
            c.changeDynamics(self.robot, link, linearDamping=0.0, angularDamping=0.0)
            if self.config.mass_scale != 1.0:
                mass, _, inertia = c.getDynamicsInfo(self.robot, link)[:3]
                c.changeDynamics(
                    self.robot,
                    link,
                    mass=mass * self.config.mass_scale,
                    localInertiaDiagonal=[v * self.config.mass_scale for v in inertia],
                )
        for link in self._foot_links:
            c.changeDynamics(self.robot, link, lateralFriction=cfg.lateral_friction)
        # PyBullet reports (and resets) the base's inertial frame: the centre of mass, turned onto the
        # principal axes of the URDF's inertia tensor. The base frame is the URDF trunk link frame.
        inertial = c.getDynamicsInfo(self.robot, -1)
        self._com_offset = np.asarray(inertial[3])
        self._inertial_orientation = np.asarray(inertial[4])  # principal axes in the link frame
        self._link_from_inertial = quat_conjugate(self._inertial_orientation)
        self.total_mass = sum(
            c.getDynamicsInfo(self.robot, link)[0] for link in [-1, *range(c.getNumJoints(self.robot))]
        )
        self._target_filter = ButterworthLowPass(cfg.target_filter_cutoff_hz, cfg.physics_rate_hz, cv.NUM_JOINTS)
        self._target_urdf = np.zeros(cv.NUM_JOINTS)
        self._tau_urdf = np.zeros(cv.NUM_JOINTS)
        self._box_id: int | None = None
        self._box_launched = False
        self.time = 0.0
        self.tick = 0
        self._accel_world = np.zeros(3)
        self._contacts: tuple | None = None
        self._contacts_tick = -1
        self._base: tuple | None = None
        self._base_tick = -1

    def _exclude_adjacent_self_collisions(self) -> None:
        """Siblings under one joint frame (a hip's shoulder cylinder and its thigh) overlap by design
        in the URDF and would push each other apart forever; parent-child pairs are already excluded
        by the load flag. Every other pair (a calf against the trunk, one leg against another) collides."""
        c = self._client
        parents = {j: c.getJointInfo(self.robot, j)[16] for j in range(c.getNumJoints(self.robot))}
        for a, parent_a in parents.items():
            for b, parent_b in parents.items():
                if a < b and parent_a == parent_b and parent_a >= 0:
                    c.setCollisionFilterPair(self.robot, self.robot, a, b, 0)

    def joint_tree(self) -> list[tuple[str, str, str, bool]]:
        """Every URDF joint as (joint name, parent link, child link, fixed), in the URDF's order."""
        c, out = self._client, []
        for j in range(c.getNumJoints(self.robot)):
            info = c.getJointInfo(self.robot, j)
            out.append(
                (info[1].decode(), self._link_names[info[16]], info[12].decode(), info[2] == pybullet.JOINT_FIXED)
            )
        return out

    def link_frames(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World pose (position, quaternion x y z w) of every URDF link frame now, the trunk's included."""
        position, orientation, _, _ = self._base_state()
        frames = {"trunk": (position, orientation)}
        indices = list(range(self._client.getNumJoints(self.robot)))
        # computeForwardKinematics: PyBullet's cached link poses are one physics tick behind the joint states
        states = self._client.getLinkStates(self.robot, indices, computeForwardKinematics=1)
        for index, state in zip(indices, states, strict=True):
            frames[self._link_names[index]] = (np.asarray(state[4]), np.asarray(state[5]))
        return frames

    def self_contacts(self) -> list[tuple[str, str]]:
        """Pairs of the robot's own links that touch now (after a reset or a step)."""
        self._client.performCollisionDetection()
        points = self._client.getContactPoints(bodyA=self.robot, bodyB=self.robot)
        return sorted({tuple(sorted((self._link_names[p[3]], self._link_names[p[4]]))) for p in points})

    def close(self) -> None:
        """Disconnect from the physics server."""
        self._client.disconnect()

    # ------------------------------------------------------------------ reset
    def pose_self_contacts(self, pose: InitialPose) -> list[tuple[str, str]]:
        """The pairs of the robot's own links that touch when it is placed at `pose` (nothing simulated):
        a start pose with any is a leg inside the body, which the physics would resolve violently."""
        self._place(pose)
        return self.self_contacts()

    def draw_clear_pose(self, draw: Callable[[], InitialPose], attempts: int = 100) -> InitialPose:
        """`draw()` again until the pose leaves the robot clear of itself (a random pose puts a leg inside the
        body in about a fifth of draws); an error after `attempts`."""
        for _ in range(attempts):
            pose = draw()
            if not self.pose_self_contacts(pose):
                return pose
        raise RuntimeError(f"no start pose without self-intersection in {attempts} draws")

    def reset(self, pose: InitialPose | None = None, rebuild_world: bool = False) -> None:
        """Place the robot at `pose` with zero velocities, then settle briefly under PD hold."""
        pose = pose or InitialPose()
        if rebuild_world:
            self._build_world()
        self._place(pose)
        settle_ticks = int(round(self.config.settle_time / self.dt))
        self.advance(settle_ticks)
        self.time = 0.0
        self.tick = 0
        self._contacts = self._base = None

    def _place(self, pose: InitialPose) -> None:
        """Put the robot at `pose` with zero velocities and hold targets there (no physics step)."""
        c = self._client
        if self._box_id is not None:
            c.removeBody(self._box_id)
            self._box_id = None
        self._box_launched = False
        orientation = quat_from_rpy(pose.roll, pose.pitch, pose.yaw)
        # heights are above z = 0; where the ground rises above it (rough terrain) the robot starts higher and
        # drops onto it while settling, so no leg starts inside a cell (a body contact, an instant fall)
        lift = TERRAINS[self.config.scenario].start_lift(self.config)
        com = np.array([pose.x, pose.y, pose.height + lift]) + quat_to_matrix(orientation) @ self._com_offset
        principal = quat_multiply(orientation, self._inertial_orientation)
        c.resetBasePositionAndOrientation(self.robot, com.tolist(), principal.tolist())
        c.resetBaseVelocity(self.robot, [0, 0, 0], [0, 0, 0])
        joints_urdf = cv.to_urdf(np.asarray(pose.joints, dtype=np.float64))
        for joint_id, angle in zip(self._urdf_joint_ids, joints_urdf, strict=True):
            c.resetJointState(self.robot, joint_id, float(angle), 0.0)
        self._target_filter.reset(joints_urdf)
        self._target_urdf = joints_urdf.copy()
        self._tau_urdf = np.zeros(cv.NUM_JOINTS)
        self._accel_world = np.zeros(3)
        self.time = 0.0
        self.tick = 0
        self._contacts = self._base = None

    # ------------------------------------------------------------------ stepping
    def set_target(self, q_target: np.ndarray) -> None:
        """Set the desired joint positions (canonical), clamped to the joint limits."""
        q = np.asarray(q_target, dtype=np.float64)
        if q.shape != (cv.NUM_JOINTS,) or not np.all(np.isfinite(q)):
            raise ValueError(f"joint target must be 12 finite values in canonical order, got {q!r}")
        self._target_urdf = cv.to_urdf(cv.clamp_to_limits(q))

    def step(self, q_target: np.ndarray) -> None:
        """Hold `q_target` for one control period (physics_rate / control_rate ticks)."""
        self.set_target(q_target)
        self.advance(self.config.ticks_per_control)

    def step_sampled(self, q_target: np.ndarray, samples: int) -> list[RawSensors]:
        """Hold `q_target` for one control period and read the sensors `samples` times in it, evenly
        (the last at the control instant): what a robot driver streams at the sensor rate."""
        ticks = self.config.ticks_per_control
        if samples < 1 or ticks % samples:
            raise ValueError(f"{samples} sensor samples do not divide the {ticks} physics ticks of a control period")
        self.set_target(q_target)
        out = []
        for _ in range(samples):
            self.advance(ticks // samples)
            out.append(self.read_sensors())
        return out

    def advance(self, ticks: int) -> None:
        """Run `ticks` physics ticks of filtered-target PD control (the hot loop).

        PyBullet is called directly with the client id (the BulletClient wrapper costs a lookup per
        call) and the filter and PD run on preallocated arrays: at 1 kHz the Python overhead per tick
        is what separates this loop from a bare one.
        """
        cid = self._client._client
        robot, ids = self.robot, self._urdf_joint_ids
        get_states, set_control, step = (
            pybullet.getJointStates,
            pybullet.setJointMotorControlArray,
            pybullet.stepSimulation,
        )
        kp, kd, limit = self.kp, self.kd, self.config.torque_limit
        filt, target = self._target_filter, self._target_urdf
        fb, fa = filt.b, filt.a
        x_prev, y = filt.state()
        torque_mode = pybullet.TORQUE_CONTROL
        box = self.config.box_attack
        armed = box.enabled and not self._box_launched
        launch_tick = int(np.ceil(box.time / self.dt - 1e-9))
        imu_tick = ticks - min(self.config.imu_average_ticks, ticks)
        tau = self._tau_urdf
        tick = self.tick
        # the filter's difference equation y = b (x + x_prev) - a y, inlined; from the second tick on
        # x_prev is the target, so b (x + x_prev) is the constant `drive` (the same floating-point value)
        drive = fb * (target + target)
        y_next = fb * (target + x_prev) - fa * y
        for i in range(ticks):
            if armed and tick >= launch_tick:
                self.tick, self.time = tick, tick * self.dt
                self._launch_box()
                armed = False
            y = y_next
            states = get_states(robot, ids, physicsClientId=cid)
            q = np.array([s[0] for s in states])
            dq = np.array([s[1] for s in states])
            tau = np.minimum(np.maximum(kp * (y - q) - kd * dq, -limit), limit)
            set_control(robot, ids, torque_mode, forces=tau.tolist(), physicsClientId=cid)  # lists convert faster
            if i == imu_tick:
                v_before = pybullet.getBaseVelocity(robot, physicsClientId=cid)[0]
            step(physicsClientId=cid)
            tick += 1
            y_next = drive - fa * y
        if ticks > 0:
            x_prev = target
        self.tick, self.time = tick, tick * self.dt
        filt.set_state(x_prev, y)
        if ticks > 0:
            self._tau_urdf = tau
            v_after = pybullet.getBaseVelocity(robot, physicsClientId=cid)[0]
            self._accel_world = (np.asarray(v_after) - np.asarray(v_before)) / ((ticks - imu_tick) * self.dt)

    def _launch_box(self) -> None:
        """Throw the configured box at the base from `distance` away (side or above)."""
        c = self._client
        box = self.config.box_attack
        base, orientation = self._base_state()[:2]
        heading = yaw_matrix(yaw_of(orientation))
        if box.direction == "above":
            start = base + np.array([0.0, 0.0, box.distance])
            velocity = np.array([0.0, 0.0, -box.speed])
        else:
            side = heading @ np.array([0.0, 1.0, 0.0])  # robot's left in the world
            sign = 1.0 if box.direction == "left" else -1.0
            start = base + sign * box.distance * side
            flight = box.distance / box.speed
            velocity = -sign * box.speed * side + np.array([0.0, 0.0, 0.5 * GRAVITY * flight])
        half = box.size / 2
        shape = c.createCollisionShape(c.GEOM_BOX, halfExtents=[half] * 3)
        visual = c.createVisualShape(c.GEOM_BOX, halfExtents=[half] * 3, rgbaColor=[0.8, 0.2, 0.2, 1])
        self._box_id = c.createMultiBody(box.mass, shape, visual, start.tolist())
        c.resetBaseVelocity(self._box_id, velocity.tolist(), [0, 0, 0])
        self._box_launched = True

    # ------------------------------------------------------------------ sensing
    def _base_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Base-frame origin position, orientation, linear and angular velocity (world frame)."""
        if self._base_tick == self.tick and self._base is not None:
            return self._base
        cid = self._client._client  # direct calls: read_sensors runs at the sensor rate (500 Hz)
        com, principal = pybullet.getBasePositionAndOrientation(self.robot, physicsClientId=cid)
        linear, angular = pybullet.getBaseVelocity(self.robot, physicsClientId=cid)
        orientation = quat_multiply(np.asarray(principal), self._link_from_inertial)
        angular = np.asarray(angular)
        lever = quat_to_matrix(orientation) @ self._com_offset
        self._base = (np.asarray(com) - lever, orientation, np.asarray(linear) - cross(angular, lever), angular)
        self._base_tick = self.tick
        return self._base

    def read_sensors(self) -> RawSensors:
        """The robot's own sensors now, with the configured noise applied."""
        states = pybullet.getJointStates(self.robot, self._urdf_joint_ids, physicsClientId=self._client._client)
        q_dq = cv.from_urdf(np.array([s[:2] for s in states]).T)
        q, dq = q_dq[0], q_dq[1]
        tau = cv.from_urdf(self._tau_urdf)
        position, orientation, linear, angular = self._base_state()
        rot = quat_to_matrix(orientation)
        gyro = rot.T @ angular
        accel = rot.T @ (self._accel_world + np.array([0.0, 0.0, GRAVITY]))
        velocity = linear
        noise = self.config.noise
        if noise.enabled:
            rng = self._noise_rng
            q = q + rng.normal(0.0, noise.joint_position, cv.NUM_JOINTS)
            tilt = np.array([*rng.normal(0.0, noise.gravity_vector, 2), 0.0])
            orientation = quat_multiply(orientation, small_rotation(tilt))
            gyro = gyro + rng.normal(0.0, noise.base_angular_velocity, 3)
            velocity = velocity + rng.normal(0.0, noise.base_linear_velocity, 3)
        return RawSensors(
            stamp=self.time,
            joint_position=q,
            joint_velocity=dq,
            joint_torque=tau,
            imu_orientation=orientation,
            imu_angular_velocity=gyro,
            imu_linear_acceleration=accel,
            foot_forces=self._foot_forces(),
            base_position=position,
            base_linear_velocity=velocity,
        )

    def _contact_points(self) -> tuple:
        """The robot's contact points now (one PyBullet query per physics tick, shared by all readers)."""
        if self._contacts_tick != self.tick or self._contacts is None:
            self._contacts = pybullet.getContactPoints(bodyA=self.robot, physicsClientId=self._client._client)
            self._contacts_tick = self.tick
        return self._contacts

    def _foot_forces(self) -> np.ndarray:
        """Sum of the contact forces on each foot (world frame) from every other body it touches: the ground,
        rubble, a box. A foot against the robot itself is left out (PyBullet lists such a pair once, with either
        link first, so it could not be counted on both sides alike)."""
        forces = [[0.0, 0.0, 0.0] for _ in range(cv.NUM_LEGS)]
        robot = self.robot
        for point in self._contact_points():
            leg = self._foot_index.get(point[3])
            if leg is None or point[2] == robot:
                continue
            normal, f1, f2 = point[9], point[10], point[12]
            n, d1, d2, total = point[7], point[11], point[13], forces[leg]
            for axis in range(3):  # normal force plus both friction components, on python floats
                total[axis] += normal * n[axis] + f1 * d1[axis] + f2 * d2[axis]
        return np.array(forces)

    def ground_truth(self) -> GroundTruth:
        """Exact base state, feet and ground contacts (simulation only, for evaluation)."""
        c = self._client
        position, orientation, linear, angular = self._base_state()
        # computeForwardKinematics: the cached link poses are one physics tick (0.75 mm of a swinging foot) stale
        links = c.getLinkStates(self.robot, self._foot_links, computeLinkVelocity=1, computeForwardKinematics=1)
        feet = np.array([state[0] for state in links])
        foot_velocities = np.array([state[6] for state in links])
        foot_contacts = np.zeros(cv.NUM_LEGS, dtype=bool)
        touching: set[str] = set()
        body_contact = False
        for point in self._contact_points():
            if point[2] not in self._ground_set:
                continue
            link = point[3]
            leg = self._foot_index.get(link)
            if leg is not None:
                foot_contacts[leg] = True
            else:
                body_contact = True
            touching.add(self._link_names[link])
        return GroundTruth(
            stamp=self.time,
            base_position=position,
            base_orientation=orientation,
            base_linear_velocity=linear,
            base_angular_velocity=angular,
            foot_positions=feet,
            foot_velocities=foot_velocities,
            foot_contacts=foot_contacts,
            body_ground_contact=body_contact,
            contact_links=sorted(touching),
        )

    @property
    def box_position(self) -> np.ndarray | None:
        """World position of the attack box, once launched."""
        if self._box_id is None:
            return None
        return np.asarray(self._client.getBasePositionAndOrientation(self._box_id)[0])
