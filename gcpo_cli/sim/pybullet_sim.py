"""PyBullet backend: one DIRECT-mode physics client per instance, robot from generated URDF."""

from __future__ import annotations

import os
import tempfile

import numpy as np
import pybullet

from gcpo_cli.robot import RobotDescription, kinematics, to_urdf
from gcpo_cli.rotations import quat_conjugate, quat_multiply, quat_to_matrix
from gcpo_cli.sim.base import SimState, View, state_from_base

_JOINT_LINKS = [leg * 4 + k for leg in range(4) for k in range(3)]  # revolute joints
_FOOT_LINKS = [leg * 4 + 3 for leg in range(4)]  # fixed foot links


class PyBulletSim:
    """A batch of PyBullet worlds stepped one after another in this process."""

    def __init__(
        self, num_envs: int, robot: RobotDescription, foot_friction: float, ground_friction: float
    ) -> None:
        self.num_envs = num_envs
        self._foot_friction = foot_friction
        self._tmp = tempfile.TemporaryDirectory(prefix="gcpo_urdf_")
        self._clients = [pybullet.connect(pybullet.DIRECT) for _ in range(num_envs)]
        self._ground = []
        for c in self._clients:
            plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=c)
            ground = pybullet.createMultiBody(0, plane, physicsClientId=c)
            pybullet.changeDynamics(ground, -1, lateralFriction=ground_friction, physicsClientId=c)
            self._ground.append(ground)
        self._bodies = [-1] * num_envs
        self._geometry = kinematics.Geometry.of([robot] * num_envs)
        self._base_inertial = np.zeros((num_envs, 3))  # base CoM in the base link frame
        self._base_inertial_quat = np.tile([0.0, 0.0, 0.0, 1.0], (num_envs, 1))
        self._to_link_quat = np.tile(np.eye(4), (num_envs, 1, 1))  # q_link = M q_com
        self._push_force = np.zeros((num_envs, 3))
        self._push_left = np.zeros(num_envs)
        self._dt = np.full(num_envs, 1.0 / 240.0)
        self._holds: dict[int, int] = {}  # env -> fixed-base constraint (hold_base)
        self.build(np.arange(num_envs), [robot] * num_envs)

    def _urdf_path(self, robot: RobotDescription) -> str:
        path = os.path.join(self._tmp.name, f"{robot.digest()}.urdf")
        if not os.path.exists(path):
            with open(path + ".tmp", "w") as f:
                f.write(to_urdf(robot))
            os.replace(path + ".tmp", path)
        return path

    def build(self, env_ids: np.ndarray, robots: list[RobotDescription]) -> None:
        for i, robot in zip(env_ids, robots, strict=True):
            c = self._clients[i]
            if self._bodies[i] >= 0:
                pybullet.removeBody(self._bodies[i], physicsClientId=c)
                self._holds.pop(i, None)  # its constraints went with it
            body = pybullet.loadURDF(
                self._urdf_path(robot),
                [0, 0, robot.nominal_base_height],
                flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=c,
            )
            pybullet.changeDynamics(
                body, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=c
            )
            for link in _FOOT_LINKS:
                pybullet.changeDynamics(
                    body, link, lateralFriction=self._foot_friction, physicsClientId=c
                )
            # Release PyBullet's default velocity motors so that only our torques act.
            pybullet.setJointMotorControlArray(
                body, _JOINT_LINKS, pybullet.VELOCITY_CONTROL, forces=[0.0] * 12, physicsClientId=c
            )
            info = pybullet.getDynamicsInfo(body, -1, physicsClientId=c)
            self._base_inertial[i] = info[3]
            self._base_inertial_quat[i] = info[4]
            self._to_link_quat[i] = _right_multiplication(quat_conjugate(np.array([info[4]]))[0])
            self._geometry.set([i], [robot])
            self._bodies[i] = body

    def reset_state(self, env_ids, base_pos, base_quat, base_lin_vel, base_ang_vel, q, qd) -> None:
        rot = quat_to_matrix(base_quat)
        offset = np.einsum("nij,nj->ni", rot, self._base_inertial[env_ids])
        com_pos = base_pos + offset
        com_quat = quat_multiply(base_quat, self._base_inertial_quat[env_ids])
        com_vel = base_lin_vel + kinematics.cross(base_ang_vel, offset)
        for k, i in enumerate(env_ids):
            c, b = self._clients[i], self._bodies[i]
            pybullet.resetBasePositionAndOrientation(b, com_pos[k], com_quat[k], physicsClientId=c)
            pybullet.resetBaseVelocity(b, com_vel[k], base_ang_vel[k], physicsClientId=c)
            for j, link in enumerate(_JOINT_LINKS):
                pybullet.resetJointState(b, link, q[k, j], qd[k, j], physicsClientId=c)
        self._push_left[env_ids] = 0.0

    def set_gravity(self, env_ids, gravity) -> None:
        for k, i in enumerate(env_ids):
            pybullet.setGravity(*gravity[k], physicsClientId=self._clients[i])

    def set_time_step(self, env_ids, dt) -> None:
        for k, i in enumerate(env_ids):
            pybullet.setTimeStep(float(dt[k]), physicsClientId=self._clients[i])
        self._dt[env_ids] = dt

    def hold_base(self, env_ids, held: bool) -> None:
        """Fix the base where it is (a robot hanging in a test rig), or let it go again."""
        for i in env_ids:
            c, b = self._clients[i], self._bodies[i]
            if self._holds.get(i) is not None:
                pybullet.removeConstraint(self._holds.pop(i), physicsClientId=c)
            if held:
                pos, quat = pybullet.getBasePositionAndOrientation(b, physicsClientId=c)
                self._holds[i] = pybullet.createConstraint(
                    b,
                    -1,
                    -1,
                    -1,
                    pybullet.JOINT_FIXED,
                    [0, 0, 0],
                    [0, 0, 0],
                    pos,
                    childFrameOrientation=quat,
                    physicsClientId=c,
                )

    def apply_base_force(self, env_ids, force, duration) -> None:
        self._push_force[env_ids] = force
        self._push_left[env_ids] = duration

    def step(self, torques: np.ndarray) -> SimState:
        # Each world is stepped and read back at once, while its data is still in cache.
        pushing = self._push_left > 0
        rows = []
        per_env = torques.tolist()  # PyBullet reads Python lists several times faster than rows
        for i, c in enumerate(self._clients):
            b = self._bodies[i]
            pybullet.setJointMotorControlArray(
                b, _JOINT_LINKS, pybullet.TORQUE_CONTROL, forces=per_env[i], physicsClientId=c
            )
            if pushing[i]:
                pos = pybullet.getBasePositionAndOrientation(b, physicsClientId=c)[0]
                pybullet.applyExternalForce(
                    b, -1, self._push_force[i], pos, pybullet.WORLD_FRAME, physicsClientId=c
                )
            pybullet.stepSimulation(physicsClientId=c)
            rows.append(self._query(i))
        self._push_left = np.where(pushing, self._push_left - self._dt, self._push_left)
        return self._state(rows, None)

    def read(self, env_ids: np.ndarray | None = None) -> SimState:
        ids = np.arange(self.num_envs) if env_ids is None else np.asarray(env_ids)
        return self._state([self._query(i) for i in ids], env_ids)

    def _query(self, i: int) -> tuple:
        """Base pose and twist, joint states and the feet's normal contact forces, as one flat
        tuple: all that is asked of the engine (the rest: :func:`state_from_base`). Plain
        Python floats until the batch becomes one array: numpy scalar updates cost more."""
        c, b = self._clients[i], self._bodies[i]
        pos, orn = pybullet.getBasePositionAndOrientation(b, physicsClientId=c)
        lin, ang = pybullet.getBaseVelocity(b, physicsClientId=c)
        q, qd, _, _ = zip(*pybullet.getJointStates(b, _JOINT_LINKS, physicsClientId=c), strict=True)
        force = [0.0, 0.0, 0.0, 0.0]
        for cp in pybullet.getContactPoints(b, self._ground[i], physicsClientId=c):
            if cp[3] % 4 == 3:  # a foot link
                force[cp[3] // 4] += cp[9]
        return pos + orn + lin + ang + q + qd + tuple(force)

    def _state(self, rows: list[tuple], env_ids) -> SimState:
        ids = slice(None) if env_ids is None else np.asarray(env_ids)  # every instance: no copies
        flat = np.array(rows)
        com_base, quat_com, v_com_base, w = (
            flat[:, 0:3],
            flat[:, 3:7],
            flat[:, 7:10],
            flat[:, 10:13],
        )
        q, qd, foot_force = flat[:, 13:25], flat[:, 25:37], flat[:, 37:41]
        base_quat = np.einsum("nij,nj->ni", self._to_link_quat[ids], quat_com)
        rot = quat_to_matrix(base_quat)
        offset = np.einsum("nij,nj->ni", rot, self._base_inertial[ids])
        geom = self._geometry if env_ids is None else self._geometry.subset(ids)
        return state_from_base(
            geom,
            com_base - offset,
            base_quat,
            rot,
            v_com_base - kinematics.cross(w, offset),
            w,
            q,
            qd,
            foot_force,
        )

    def camera_image(self, env_id: int, view: View) -> np.ndarray:
        """The software renderer (TinyRenderer: no display, no GPU); the robot is drawn from its
        collision shapes, which are all the generated URDF has."""
        up = [0.0, 0.0, 1.0]
        matrix = pybullet.computeViewMatrix(view.eye().tolist(), list(view.target), up)
        aspect = view.width / view.height
        projection = pybullet.computeProjectionMatrixFOV(view.fov_deg, aspect, 0.05, 50.0)
        _, _, rgba, _, _ = pybullet.getCameraImage(
            view.width,
            view.height,
            matrix,
            projection,
            renderer=pybullet.ER_TINY_RENDERER,
            physicsClientId=self._clients[env_id],
        )
        return np.reshape(np.asarray(rgba, dtype=np.uint8), (view.height, view.width, 4))[..., :3]

    def close(self) -> None:
        for c in self._clients:
            if pybullet.isConnected(c):
                pybullet.disconnect(c)
        self._clients = []
        self._tmp.cleanup()


def _right_multiplication(r: np.ndarray) -> np.ndarray:
    """The 4x4 matrix M with M q = q * r for quaternions x, y, z, w (a constant r per robot)."""
    rx, ry, rz, rw = r
    return np.array([[rw, rz, -ry, rx], [-rz, rw, rx, ry], [ry, -rx, rw, rz], [-rx, -ry, -rz, rw]])
