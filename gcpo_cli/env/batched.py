"""The constrained locomotion MDP, natively batched: N simulator instances, one set of arrays.

Observation, reward terms, costs and constraint checks are computed for all instances at once;
only the simulator calls loop over instances (inside the backend).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from gcpo_cli.actuator.factory import make_actuator
from gcpo_cli.env import constraints as C
from gcpo_cli.env import rewards as R
from gcpo_cli.env.layout import (
    ACTION_DIM,
    COMMAND_DIM,
    N_ACTION_HISTORY,
    N_VELOCITY_HISTORY,
    OBS_DIM,
)
from gcpo_cli.env.protocol import StepRecord, step_info
from gcpo_cli.env.randomize import EpisodeDraw, StepNoise, draw_command, draw_episode
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES, REWARD_NAMES, RHO_NAMES, EnvConfig
from gcpo_cli.env.support import distance_to_support, zmp_cart_table
from gcpo_cli.robot import FOOT_NAMES
from gcpo_cli.rotations import euler_to_quat, matrix_to_euler, to_body
from gcpo_cli.sim.base import SimState

_N_KAPPA = len(KAPPA_NAMES)  # eta's first columns: one per kappa term, in their order
_FALL = ETA_NAMES.index("fall")  # then the fall


def make_sim(cfg: EnvConfig, num_envs: int):
    """The ``sim.backend`` engine for ``num_envs`` instances (each imported only when used)."""
    if cfg.backend == "mujoco":
        from gcpo_cli.sim.mujoco_sim import MuJoCoSim

        time_step = cfg.control_dt / cfg.substeps  # until a reset sets each instance's own
        return MuJoCoSim(
            num_envs, cfg.robot, cfg.foot_friction, cfg.ground_friction, cfg.gravity, time_step
        )
    from gcpo_cli.sim.pybullet_sim import PyBulletSim

    return PyBulletSim(num_envs, cfg.robot, cfg.foot_friction, cfg.ground_friction)


def observation_space() -> gym.spaces.Box:
    return gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)


def action_space(cfg: EnvConfig) -> gym.spaces.Box:
    limit = float(cfg.robot.spec["joint_limits"]["position"])
    return gym.spaces.Box(-limit, limit, (ACTION_DIM,), np.float32)


def _columns(*columns: np.ndarray) -> np.ndarray:
    """(N, k) from k arrays (N,), as ``np.stack(columns, axis=1)`` gives it, at a third of its
    cost on batches this small (it runs four times a step)."""
    out = np.empty((len(columns[0]), len(columns)), dtype=np.result_type(*columns))
    for k, column in enumerate(columns):
        out[:, k] = column
    return out


def _base_frame(s: SimState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll-pitch-yaw and the base-frame linear and angular velocities: what the observation
    and the reward terms both read, computed once per step."""
    rot = s.base_rot
    return matrix_to_euler(rot), to_body(rot, s.base_lin_vel), to_body(rot, s.base_ang_vel)


class BatchedANYmalEnv(VectorEnv):
    """``num_envs`` ANYmal instances tracking velocity commands under the paper's constraints.

    ``env_offset``/``total_envs`` place this batch inside a larger one spread over worker
    processes: instance k always draws from stream ``env_offset + k`` of the seed, so results
    do not depend on how instances are split over processes.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}
    cost_names = KAPPA_NAMES
    eta_names = ETA_NAMES

    def __init__(
        self,
        cfg: EnvConfig,
        num_envs: int,
        autoreset: bool = True,
        env_offset: int = 0,
        total_envs: int | None = None,
    ) -> None:
        self.cfg = cfg
        self.num_envs = num_envs
        self.autoreset = autoreset
        self._offset, self._total = env_offset, total_envs or num_envs
        self.single_observation_space = observation_space()
        self.single_action_space = action_space(cfg)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.noise_scale = cfg.randomization.noise_scale
        self.reward_scale = cfg.curriculum_scale
        self.sim = make_sim(cfg, num_envs)
        mine = slice(env_offset, env_offset + num_envs)  # of a per-instance gain scale
        self.actuator = make_actuator(cfg.actuator, num_envs, cfg.robot, mine)
        self._spawn(None)
        n = num_envs
        self.draws: list[EpisodeDraw | None] = [None] * n
        self._gravity, self._torque_scale, self._k_damp, self._dt = (np.ones(n) for _ in range(4))
        self.command = np.zeros((n, COMMAND_DIM))
        self._nominal_feet = np.tile(cfg.robot.nominal_feet, (n, 1, 1))
        self._foot_radius = np.full(n, cfg.robot.foot_radius)
        self._action_hist = np.zeros((n, N_ACTION_HISTORY, ACTION_DIM))
        self._qd_hist = np.zeros((n, N_VELOCITY_HISTORY, ACTION_DIM))
        self._filtered = np.zeros((n, ACTION_DIM))
        self._q_prev = np.zeros((n, ACTION_DIM))
        self._foot_vel_prev = np.zeros((n, len(FOOT_NAMES), 3))
        self._com_vel_prev = np.zeros((n, 3))
        self._cost_prev = np.zeros((n, len(KAPPA_NAMES)))
        self.steps = np.zeros(n, dtype=np.int64)
        self.torque = np.zeros((n, ACTION_DIM))
        self.state: SimState | None = None

    # -- curriculum --------------------------------------------------------------------------
    def set_curriculum(self, noise_scale: float | None = None, reward_scale: float | None = None):
        """The trainer's handle on s_c (noise, damping range) and k_c (penalty coefficients)."""
        if noise_scale is not None:
            self.noise_scale = float(np.clip(noise_scale, 0.0, 1.0))
        if reward_scale is not None:
            self.reward_scale = float(np.clip(reward_scale, 0.0, 1.0))

    def set_command(self, command: np.ndarray) -> None:
        """Replace the commanded velocity (N, 3) mid-episode: forward, lateral, yaw rate."""
        self.command[:] = np.asarray(command, dtype=float).reshape(self.num_envs, COMMAND_DIM)

    def hang(self, env_ids: np.ndarray, height: float) -> None:
        """Lift the bases by ``height`` and hold them there, legs free (a test rig); the next
        reset of an instance lets it go."""
        ids = np.asarray(env_ids)
        s, zeros = self.state, np.zeros((len(ids), 3))
        lifted = s.base_pos[ids] + [0.0, 0.0, height]
        self.sim.reset_state(ids, lifted, s.base_quat[ids], zeros, zeros, s.q[ids], s.qd[ids])
        self.sim.hold_base(ids, True)
        fresh = self.sim.read(ids)
        for name, value in vars(fresh).items():
            getattr(self.state, name)[ids] = value

    def push(self, env_ids: np.ndarray, force: np.ndarray, duration: np.ndarray) -> None:
        """Push the bases with horizontal world forces (k, 3) N for (k,) s (evaluation)."""
        self.sim.apply_base_force(np.asarray(env_ids), np.asarray(force), np.asarray(duration))

    # -- reset ---------------------------------------------------------------------------------
    def _spawn(self, seed: int | None) -> None:
        """Two streams per instance (episode draws, step noise) from the seed."""
        mine = np.random.SeedSequence(seed).spawn(self._total)[self._offset :][: self.num_envs]
        pairs = [s.spawn(2) for s in mine]
        self._rngs = [np.random.default_rng(episode) for episode, _ in pairs]
        self._noise = StepNoise(self.cfg, [noise for _, noise in pairs])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Reset every instance; ``options={"command": (N, 3)}`` replaces the drawn commands."""
        if seed is not None or self.state is None:
            self._spawn(seed)
        self._reset_envs(np.arange(self.num_envs))
        if options and options.get("command") is not None:
            self.set_command(options["command"])
        return self._observe(None), {}

    def _reset_envs(self, ids: np.ndarray) -> None:
        draws = [draw_episode(self.cfg, self._rngs[i], self.noise_scale) for i in ids]
        rebuild = [
            (i, d.robot)
            for i, d in zip(ids, draws, strict=True)
            if self.draws[i] is None or d.robot.digest() != self.draws[i].robot.digest()
        ]
        self.sim.hold_base(ids, False)
        if rebuild:
            self.sim.build(np.array([i for i, _ in rebuild]), [r for _, r in rebuild])
        for i, d in zip(ids, draws, strict=True):
            self.draws[i] = d
            self._gravity[i], self._torque_scale[i] = d.gravity, d.torque_scale
            self._k_damp[i], self._dt[i] = d.k_damp, d.control_dt
            self.command[i] = d.command
            self._nominal_feet[i] = d.robot.nominal_feet
            self._foot_radius[i] = d.robot.foot_radius
        k = len(ids)
        q0 = np.stack([d.q0 for d in draws])
        feet = np.stack([d.robot.foot_positions(d.q0) for d in draws])
        height = -feet[:, :, 2].min(axis=1) + self._foot_radius[ids]
        base_pos = np.column_stack([np.zeros((k, 2)), height])
        self.sim.set_gravity(ids, np.column_stack([np.zeros((k, 2)), -self._gravity[ids]]))
        self.sim.set_time_step(ids, self._dt[ids] / self.cfg.substeps)
        zeros = np.zeros((k, 3))
        self.sim.reset_state(
            ids, base_pos, euler_to_quat(zeros), zeros, zeros, q0, np.zeros((k, ACTION_DIM))
        )
        if self.state is None or len(ids) == self.num_envs:
            self.state = self.sim.read()
        else:
            fresh = self.sim.read(ids)
            for name, value in vars(fresh).items():
                getattr(self.state, name)[ids] = value
        self._action_hist[ids] = q0[:, None, :]
        self._qd_hist[ids] = 0.0
        self._filtered[ids] = q0
        self.actuator.reset(ids, q0)
        self._q_prev[ids] = q0
        self._foot_vel_prev[ids] = self.state.foot_vel[ids]
        self._com_vel_prev[ids] = self.state.com_vel[ids]
        self._cost_prev[ids] = 0.0
        self.steps[ids] = 0
        self.torque[ids] = 0.0

    # -- step ----------------------------------------------------------------------------------
    def step(self, actions: np.ndarray):
        cfg, s = self.cfg, self.state
        actions = np.clip(
            np.asarray(actions, dtype=float).reshape(self.num_envs, ACTION_DIM),
            self.single_action_space.low,
            self.single_action_space.high,
        )
        obs_noise, act_noise = self._noise.draw(self.noise_scale)
        self._action_hist[:, 1:] = self._action_hist[:, :-1]
        self._action_hist[:, 0] = actions  # J^des_t: the policy output, before noise and filter
        target = actions if act_noise is None else actions + act_noise
        k = self._k_damp[:, None]
        self._filtered = k * target + (1.0 - k) * self._filtered
        drive = self.actuator
        for sub in range(cfg.substeps):
            if sub == 0 or not drive.hold:
                tau = drive(self._filtered, s.q, s.qd, self._dt)
                self.torque = np.clip(
                    self._torque_scale[:, None] * tau, -cfg.torque_limit, cfg.torque_limit
                )
            s = self.state = self.sim.step(self.torque)
        self.steps += 1
        qdd = (s.qd - self._qd_hist[:, 0]) / self._dt[:, None]
        base = _base_frame(s)
        reward, terms, costs, eta = self._evaluate(s, qdd, base)
        self._qd_hist[:, 1:] = self._qd_hist[:, :-1]
        self._qd_hist[:, 0] = s.qd
        self._q_prev = s.q.copy()
        self._foot_vel_prev = s.foot_vel.copy()
        self._com_vel_prev = s.com_vel.copy()
        self._cost_prev = costs.copy()
        terminated = eta.any(axis=1)
        truncated = (self.steps >= cfg.max_episode_steps) & ~terminated
        causes = (
            np.array(
                [",".join(n for n, f in zip(ETA_NAMES, row, strict=True) if f) for row in eta],
                dtype=object,
            )
            if terminated.any()
            else np.full(self.num_envs, "", dtype=object)
        )
        command_now = self.command.copy()  # what this step's reward and base_twist answer
        if cfg.resample_steps is not None:  # a new command mid-episode (task.resample_s)
            due = (self.steps % cfg.resample_steps == 0) & ~(terminated | truncated)
            for i in np.flatnonzero(due):
                self.command[i] = draw_command(cfg, self._rngs[i])
        clean = self._observation(base)
        obs = (clean if obs_noise is None else clean + obs_noise).astype(np.float32)
        infos = step_info(
            StepRecord(
                state=s,
                observation=clean,
                command=command_now,
                joint_target=self._filtered,
                torque=self.torque,
                joint_acceleration=qdd,
                contact_threshold=cfg.contact_threshold,
                reward_terms=terms,
                costs=costs,
                eta=eta,
                termination_cause=causes,
            )
        )
        done = terminated | truncated
        if self.autoreset and done.any():
            ids = np.flatnonzero(done)
            infos["final_obs"], infos["_final_obs"] = obs.copy(), done
            self._reset_envs(ids)
            obs[ids] = self._observe(obs_noise)[ids]
        return obs, reward.astype(np.float32), terminated, truncated, infos

    def _evaluate(self, s: SimState, qdd: np.ndarray, base: tuple[np.ndarray, ...]):
        """Reward, its terms, the kappa costs and the eta flags for the state just reached;
        ``qdd`` is the joint acceleration over the last control step, ``base`` the state's
        :func:`_base_frame`."""
        cfg, con = self.cfg, self.cfg.constraints
        dt = self._dt
        rpy, v_b, w_b = base
        feet_base = to_body(s.base_rot, s.foot_pos - s.base_pos[:, None, :])
        foot_height = s.foot_pos[:, :, 2] - self._foot_radius[:, None]
        contact = s.foot_force > cfg.contact_threshold
        com_acc = (s.com_vel - self._com_vel_prev) / dt[:, None]
        zmp = zmp_cart_table(s.com_pos, com_acc, self._gravity)
        support = distance_to_support(zmp, s.foot_pos[:, :, :2], contact)
        nominal = self._nominal_feet

        raw = _columns(
            R.linear_velocity(v_b, self.command, cfg.kernel_scales[0]),
            R.angular_velocity(w_b, self.command, cfg.kernel_scales[1]),
            R.torque(self.torque),
            R.foot_acceleration(s.foot_vel, self._foot_vel_prev),
            R.foot_slip(s.foot_vel, contact),
            R.smoothness(s.q, self._q_prev),
            R.orientation(rpy),
        )
        coefs = cfg.reward_coefs * np.where(cfg.reward_curriculum, self.reward_scale, 1.0)
        weighted = raw * coefs
        terms = {name: weighted[:, i] for i, name in enumerate(REWARD_NAMES)}
        reward = weighted.sum(axis=1)

        if con.rho_enabled:
            rho = (
                _columns(
                    C.rho_joint_speed(s.qd, con.rho.joint_speed),
                    C.rho_joint_acceleration(qdd, con.rho.joint_acceleration),
                    C.rho_foot_clearance(foot_height, s.foot_vel, con.foot_clearance_height),
                    C.rho_foot_region(feet_base, nominal, con.rho.foot_region),
                )
                * con.rho_coefs
            )
            terms.update({f"rho_{name}": rho[:, i] for i, name in enumerate(RHO_NAMES)})
            reward = reward + rho.sum(axis=1)

        costs = _columns(
            C.kappa_joint_speed(s.qd, con.kappa.joint_speed),
            C.kappa_joint_acceleration(qdd, con.kappa.joint_acceleration),
            C.kappa_foot_region(feet_base, nominal, con.kappa.foot_region),
            C.kappa_zmp(zmp, s.com_pos[:, :2], support, con.zmp_support_margin),
            C.kappa_foot_contacts(contact),
        )
        if con.recovery_enabled:
            terms["recovery"] = C.recovery_reward(costs, self._cost_prev, con.recovery)
            reward = reward + terms["recovery"]

        eta = np.zeros((self.num_envs, len(ETA_NAMES)), dtype=bool)
        if con.eta_enabled:
            checked = (self.steps > con.eta_grace_steps)[:, None]
            eta[:, :_N_KAPPA] = checked & _columns(
                C.eta_joint_speed(s.qd, con.eta.joint_speed),
                C.eta_joint_acceleration(qdd, con.eta.joint_acceleration),
                C.eta_foot_region(feet_base, nominal, con.eta.foot_region),
                C.eta_zmp(zmp, s.com_pos[:, :2], con.eta_zmp_distance),
                C.eta_foot_contacts(contact, con.eta_min_contacts),
            )
        eta[:, _FALL] = (s.base_pos[:, 2] < cfg.fall_min_height) | (
            np.abs(rpy[:, :2]) > cfg.fall_max_tilt
        ).any(axis=1)
        return reward, terms, costs, eta

    def _observe(self, noise: np.ndarray | None) -> np.ndarray:
        obs = self._observation(_base_frame(self.state))
        if noise is not None:
            obs = obs + noise
        return obs.astype(np.float32)

    def _observation(self, base: tuple[np.ndarray, ...]) -> np.ndarray:
        """The noise-free observation, float64; ``base`` is the state's :func:`_base_frame`."""
        s = self.state
        return np.concatenate(
            [
                s.base_pos[:, 2:3],
                *base,
                s.q,
                self._action_hist.reshape(self.num_envs, -1),
                self._qd_hist.reshape(self.num_envs, -1),
                self.command,
            ],
            axis=1,
        )

    def close_extras(self, **kwargs: Any) -> None:
        self.sim.close()
