"""MuJoCo backend: one model and data per instance, robot from generated MJCF.

One model per instance because gravity and the time step live in the model and are set per
instance (randomisation); compiled MJCF is cached by robot digest. A held base (``hold_base``,
the hanging test rig) is emulated by putting the base back and zeroing its twist after every
step, which MuJoCo's weld would do with extra constraint parameters to tune.
"""

from __future__ import annotations

import mujoco
import numpy as np

from gcpo_cli.robot import FOOT_NAMES, RobotDescription, kinematics
from gcpo_cli.robot.mjcf import to_mjcf
from gcpo_cli.rotations import quat_to_matrix
from gcpo_cli.sim.base import SimState, View, state_from_base


class MuJoCoSim:
    """A batch of MuJoCo worlds stepped one after another in this process."""

    def __init__(
        self,
        num_envs: int,
        robot: RobotDescription,
        foot_friction: float,
        ground_friction: float,
        gravity: float,
        time_step: float,
    ) -> None:
        """``gravity`` (m/s^2, downwards) and ``time_step`` (s) hold until ``set_gravity`` and
        ``set_time_step`` give an instance its own."""
        self.num_envs = num_envs
        self._friction = (foot_friction, ground_friction)
        self._nominal = (time_step, gravity)  # written into every model's MJCF
        self._xml: dict[str, str] = {}
        self._models: list[mujoco.MjModel | None] = [None] * num_envs
        self._data: list[mujoco.MjData | None] = [None] * num_envs
        self._geometry = kinematics.Geometry.of([robot] * num_envs)
        self._gravity = np.tile([0.0, 0.0, -gravity], (num_envs, 1))
        self._dt = np.full(num_envs, time_step)
        self._push_force = np.zeros((num_envs, 3))
        self._push_left = np.zeros(num_envs)
        self._pushed = np.zeros(num_envs, bool)  # pushed in the last step
        self._held: dict[int, np.ndarray] = {}  # env -> base qpos to hold
        self._renderers: dict[int, mujoco.Renderer] = {}  # env -> its renderer (gcpo render)
        self.build(np.arange(num_envs), [robot] * num_envs)

    def build(self, env_ids: np.ndarray, robots: list[RobotDescription]) -> None:
        for i, robot in zip(env_ids, robots, strict=True):
            key = robot.digest()
            if key not in self._xml:
                self._xml[key] = to_mjcf(robot, *self._friction, *self._nominal)
            model = mujoco.MjModel.from_xml_string(self._xml[key])
            model.opt.gravity[:] = self._gravity[i]
            model.opt.timestep = self._dt[i]
            self._models[i], self._data[i] = model, mujoco.MjData(model)
            self._held.pop(int(i), None)
            old = self._renderers.pop(int(i), None)
            if old is not None:
                old.close()
            self._geometry.set([i], [robot])
        model = self._models[env_ids[0]] if len(env_ids) else self._models[0]
        self._base = model.body("base").id
        feet = [model.geom(name).id for name in FOOT_NAMES]
        self._floor = model.geom("floor").id
        foot_of = np.full(model.ngeom, 4)  # 4: not a foot (base, shank ...)
        foot_of[feet] = np.arange(4)
        self._foot_of = foot_of.tolist()
        self._nq, self._nv = model.nq, model.nv

    def reset_state(self, env_ids, base_pos, base_quat, base_lin_vel, base_ang_vel, q, qd) -> None:
        rot_t = quat_to_matrix(base_quat).transpose(0, 2, 1)
        w_body = np.einsum("nij,nj->ni", rot_t, base_ang_vel)
        for k, i in enumerate(env_ids):
            m, d = self._models[i], self._data[i]
            mujoco.mj_resetData(m, d)
            d.qpos[:3] = base_pos[k]
            d.qpos[3:7] = np.roll(base_quat[k], 1)  # x, y, z, w -> w, x, y, z
            d.qpos[7:] = q[k]
            d.qvel[:3] = base_lin_vel[k]  # world frame, of the base frame origin
            d.qvel[3:6] = w_body[k]  # the free joint's angular velocity is in the body frame
            d.qvel[6:] = qd[k]
            mujoco.mj_forward(m, d)
            if int(i) in self._held:
                self._held[int(i)] = d.qpos[:7].copy()
        self._push_left[env_ids] = 0.0

    def set_gravity(self, env_ids, gravity) -> None:
        for k, i in enumerate(env_ids):
            self._models[i].opt.gravity[:] = gravity[k]
        self._gravity[env_ids] = gravity

    def set_time_step(self, env_ids, dt) -> None:
        for k, i in enumerate(env_ids):
            self._models[i].opt.timestep = float(dt[k])
        self._dt[env_ids] = dt

    def hold_base(self, env_ids, held: bool) -> None:
        for i in env_ids:
            if held:
                self._held[int(i)] = self._data[i].qpos[:7].copy()
            else:
                self._held.pop(int(i), None)

    def apply_base_force(self, env_ids, force, duration) -> None:
        self._push_force[env_ids] = force
        self._push_left[env_ids] = duration

    def step(self, torques: np.ndarray) -> SimState:
        pushing = self._push_left > 0
        # the base's external force is written only where a push acts or has just ended (a
        # write per instance and step cost ~1.5 us); the others keep mj_resetData's zeros
        touched = pushing | self._pushed
        for i in range(self.num_envs):
            m, d = self._models[i], self._data[i]
            d.ctrl[:] = torques[i]
            if touched[i]:
                d.xfrc_applied[self._base, :3] = self._push_force[i] if pushing[i] else 0.0
            mujoco.mj_step(m, d)
            held = self._held.get(i)
            if held is not None:
                d.qpos[:7] = held
                d.qvel[:6] = 0.0
                mujoco.mj_forward(m, d)
        self._pushed = pushing
        self._push_left = np.where(pushing, self._push_left - self._dt, self._push_left)
        return self.read()

    def read(self, env_ids: np.ndarray | None = None) -> SimState:
        ids = range(self.num_envs) if env_ids is None else np.asarray(env_ids)
        k = len(ids)
        qpos, qvel = np.empty((k, self._nq)), np.empty((k, self._nv))
        foot_force = np.empty((k, 4))
        for row, i in enumerate(ids):  # one pass over the instances, into preallocated rows
            d = self._data[i]
            qpos[row], qvel[row] = d.qpos, d.qvel
            foot_force[row] = self._foot_forces(d)
        base_quat = np.roll(qpos[:, 3:7], -1, axis=1)  # w, x, y, z -> x, y, z, w
        rot = quat_to_matrix(base_quat)
        w_world = np.einsum("nij,nj->ni", rot, qvel[:, 3:6])
        geom = self._geometry if env_ids is None else self._geometry.subset(np.asarray(ids))
        return state_from_base(
            geom,
            qpos[:, :3],
            base_quat,
            rot,
            qvel[:, :3],
            w_world,
            qpos[:, 7:],
            qvel[:, 6:],
            foot_force,
        )

    def _foot_forces(self, d: mujoco.MjData) -> list[float]:
        """Summed normal force of each foot's contacts with the floor.

        Only robot-floor contacts exist (the MJCF's contype/conaffinity), and with elliptic
        cones a contact's first constraint row is its normal force: one lookup per contact,
        about five times faster than asking ``mj_contactForce``. A plain loop over the few
        contacts (typically four) costs a quarter of the same in numpy calls, and adds them in
        the same order."""
        out = [0.0] * 5  # the fifth: contacts of geoms that are not feet (base, shank ...)
        if d.ncon:
            contact, force, foot_of, floor = d.contact, d.efc_force, self._foot_of, self._floor
            for adr, (g0, g1) in zip(
                contact.efc_address.tolist(), contact.geom.tolist(), strict=True
            ):
                if adr >= 0:  # -1: a contact the solver left out (not yet within its margin)
                    out[foot_of[g0 + g1 - floor]] += force[adr]
        return out[:4]

    def camera_image(self, env_id: int, view: View) -> np.ndarray:
        """MuJoCo's renderer, which needs an offscreen OpenGL (``MUJOCO_GL=egl`` or ``osmesa``;
        ``gcpo render`` checks for one first); one renderer per instance, made on first use."""
        model = self._models[env_id]
        renderer = self._renderers.get(env_id)
        if renderer is None or (renderer.width, renderer.height) != (view.width, view.height):
            if renderer is not None:
                renderer.close()
            model.vis.global_.offwidth = max(model.vis.global_.offwidth, view.width)
            model.vis.global_.offheight = max(model.vis.global_.offheight, view.height)
            model.vis.global_.fovy = view.fov_deg
            renderer = self._renderers[env_id] = mujoco.Renderer(model, view.height, view.width)
        camera = mujoco.MjvCamera()
        camera.lookat[:] = view.target
        camera.distance = view.distance
        camera.azimuth = view.azimuth_deg
        camera.elevation = view.elevation_deg
        renderer.update_scene(self._data[env_id], camera=camera)
        return renderer.render()

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers = {}
        self._models, self._data = [], []
