"""A model-based trot: diagonal pairs on a clock, Raibert foot placement, analytic IK.

The paper's guidance data comes from a whole-body trotting controller. This one is the classic
design, batched over environments and driven only by what the policy observes (base height,
attitude, twist, joints, command), so its joint targets are valid actions a* of the same MDP:

- a clock per environment; LF+RH and RF+LH alternate, each leg in stance for ``duty`` of a period;
- stance feet move opposite to the (ramped) commanded base velocity, plus PI feedback on the
  velocity error, in a gravity-aligned, heading-fixed frame;
- swing feet travel to a Raibert touchdown point, f0 + v T_stance / 2 + k (v - v_cmd), on a
  cubic path that leaves and meets the ground at the stance feet's speed, lifting to
  ``clearance`` with zero vertical speed at lift-off and touchdown (``swing_profile`` picks
  other shapes, e.g. with zero end accelerations: measured, none cut the kappa joint-acceleration
  violations, BENCHMARKS.md "a swing path with smooth ends");
- feet are placed for a level body and rotated against the measured roll and pitch (attitude
  feedback), mapped to joints by analytic IK, and stance legs get a share of the joint offset
  J^T F / k_p that would let the PD actuator carry the robot's weight without sagging;
- stance feet may push model-based ground forces on top of tracking, a lateral force and a yaw
  moment (gcpo_cli/control/stance_forces.py; ``controller=trot_omni`` sets them);
- swing legs may get a feed-forward offset (I q_dd + k_d q_d) / k_p from their planned path
  (``swing_feedforward``), so that the PD drives follow the swing: at k_p 48 the hip lagged
  its swing target by 0.3 rad at 0.8 m/s, and the front foot, behind its path, came down
  at ~2 m/s and bounced off the ground in early stance;
- the feedback gains are scheduled on the ramped forward command (``fast``);
- or (``stance_mode: force``, ``controller=trot_force``) stance legs are force sources: each
  pushes its share of a body wrench (PD laws on height, attitude, velocity, yaw rate) through
  targets at its measured joints, unloads before lift-off, and the swing starts where the foot
  is (gcpo_cli/control/balance.py). Measured: κ q̈ at 0.5 m/s 15 % -> 3-4 % of steps;
- with the force stance, the drive's damping k_d q̇ may be paid for through the lift-off, on an
  unloading leg and into the lift (``balance.unloaded_damping``, ``liftoff_damping_fade``,
  ``controller=trot_damped_liftoff``): unpaid, it braked the hind knees at every lift-off; and
  weak drives may stand it taller (``balance.height_adaptation``, balance.py).

What each option measures on every command of the task: BENCHMARKS.md "Reference controller"
(``gcpo gen-reference experiment=reference_check controller=<option>``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gcpo_cli.control import balance
from gcpo_cli.control.attitude import AttitudeFilter
from gcpo_cli.control.balance import BalanceParams, body_inertia, body_wrench, wrench_targets
from gcpo_cli.control.ik import joint_path_derivatives, leg_ik
from gcpo_cli.control.stance_forces import force_offset, stance_forces
from gcpo_cli.control.swing import LIFTS, XY_PATHS
from gcpo_cli.control.trot_params import SWING_PROFILES, TrotParams
from gcpo_cli.env.layout import obs_slices
from gcpo_cli.robot import RobotDescription
from gcpo_cli.robot.description import TUNED_GRAVITY
from gcpo_cli.robot.kinematics import Geometry, legs

if TYPE_CHECKING:
    from gcpo_cli.env.settings import EnvConfig

_S = obs_slices()
# Diagonal pairs: LF and RH together, RF and LH half a period later.
PHASE_OFFSET = np.array([0.0, 0.5, 0.5, 0.0])


def _rp_matrix(rpy: np.ndarray) -> np.ndarray:
    """Ry(pitch) Rx(roll): base frame to the heading-fixed, gravity-aligned frame."""
    cr, sr = np.cos(rpy[:, 0]), np.sin(rpy[:, 0])
    cp, sp = np.cos(rpy[:, 1]), np.sin(rpy[:, 1])
    m = np.zeros((len(rpy), 3, 3))
    m[:, 0, 0], m[:, 0, 1], m[:, 0, 2] = cp, sp * sr, sp * cr
    m[:, 1, 1], m[:, 1, 2] = cr, -sr
    m[:, 2, 0], m[:, 2, 1], m[:, 2, 2] = -sp, cp * sr, cp * cr
    return m


def _yaw_step(xy: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate (N, 4, 2) points about z by (N,) angles."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], axis=-1)


class TrotController:
    """Batched trot over ``num_envs`` environments; ``act(obs)`` gives (N, 12) joint targets."""

    def __init__(
        self,
        robot: RobotDescription,
        num_envs: int,
        dt: float,
        kp: float,
        params: TrotParams,
        kd: float = 0.0,
        torque_limit: float = np.inf,
    ) -> None:
        self.robot, self.dt, self.kp, self.kd = robot, dt, kp, kd
        self.torque_limit = torque_limit  # N m: the most a feed-forward may ask of a drive
        self.p = params
        self.balance = BalanceParams.of(params.balance)
        self.inertia = body_inertia(robot)
        self.geometry = Geometry.of([robot] * num_envs)
        self.weight = robot.total_mass * TUNED_GRAVITY
        self._foot_centre_height = self.p.height - robot.foot_radius  # base above the foot centre
        self.nominal_xy = robot.nominal_feet[:, :2]
        self.phase = np.zeros(num_envs)
        self.feet = np.zeros((num_envs, 4, 3))  # targets, heading-fixed frame
        self.liftoff = np.zeros((num_envs, 4, 3))
        self.stance = np.ones((num_envs, 4), dtype=bool)
        self.v_ref = np.zeros((num_envs, 3))  # ramped command: forward, lateral, yaw rate
        self.v_int = np.zeros((num_envs, 2))  # integral of the planar velocity error
        self.f_int = np.zeros((num_envs, 2))  # integral of the lateral and yaw-rate error
        self.h_int = np.zeros(num_envs)  # integral of the height error (force stance)
        self.still = np.ones(num_envs, dtype=bool)  # the clock is stopped (standing)
        self.attitude = None  # roll and pitch as measured, or filtered (attitude_filter_s)
        if params.attitude_filter_s > 0:
            self.attitude = AttitudeFilter(num_envs, dt, params.attitude_filter_s)
        self.reset(np.arange(num_envs))

    @classmethod
    def for_env(
        cls,
        env_cfg: EnvConfig,
        num_envs: int,
        params: TrotParams,
        dt: float | None = None,
    ) -> TrotController:
        """The trot on ``env_cfg``'s robot and drive gains (k_p, k_d), acting every ``dt``
        seconds (the environment's control step unless given)."""
        dt = env_cfg.control_dt if dt is None else dt
        return cls(
            env_cfg.robot, num_envs, dt, env_cfg.kp, params, env_cfg.kd, env_cfg.torque_limit
        )

    def reset(self, env_ids: np.ndarray) -> None:
        self.phase[env_ids] = 0.0
        self.feet[env_ids, :, :2] = self.nominal_xy
        self.feet[env_ids, :, 2] = -self._foot_centre_height
        self.liftoff[env_ids] = self.feet[env_ids]
        self.stance[env_ids] = True
        self.v_ref[env_ids] = 0.0
        self.v_int[env_ids] = 0.0
        self.f_int[env_ids] = 0.0
        self.h_int[env_ids] = 0.0
        self.still[env_ids] = True
        if self.attitude is not None:
            self.attitude.reset(env_ids)

    def leg_phase(self) -> np.ndarray:
        return (self.phase[:, None] + PHASE_OFFSET) % 1.0

    def act(self, obs: np.ndarray) -> np.ndarray:
        p, dt = self.p, self.dt
        obs = np.asarray(obs, dtype=float)
        rpy, cmd = obs[:, _S["orientation"]], obs[:, _S["command"]]
        if self.attitude is not None:
            rpy = self.attitude(rpy, obs[:, _S["angular_velocity"]])
        to_level = _rp_matrix(rpy)
        v = np.einsum("nij,nj->ni", to_level, obs[:, _S["linear_velocity"]])[:, :2]
        g = p.scheduled(self.v_ref[:, 0])
        step = g["acceleration"] * dt
        self.v_ref += np.clip(cmd - self.v_ref, -step, step)
        v_cmd = self.v_ref[:, :2]
        error = self.v_ref - np.column_stack([v, obs[:, _S["angular_velocity"]][:, 2]])
        # integral of the velocity error, bounded so that its share stays within integral_limit
        bound = g["integral_limit"] / np.maximum(g["velocity_integral"], 1e-9)
        self.v_int = np.clip(self.v_int + error[:, :2] * dt, -bound, bound)
        yaw_rate = self.v_ref[:, 2] + p.yaw_gain * error[:, 2]
        stepping = self._stepping(cmd)
        bound = p.force_integral_limit / max(p.force_integral, 1e-9)
        self.f_int = np.clip(self.f_int + error[:, 1:] * dt, -bound, bound)
        if p.stand_below > 0:  # told to stand: no integral action (wound up, it walked on)
            told_to_stand = np.abs(cmd).max(axis=1) == 0
            if p.stance_mode == "force":  # only while it walks out: from the stop on they hold
                told_to_stand &= stepping  # the body over its feet (a weak knee pushed it off)
            self.v_int[told_to_stand] = 0.0
            self.f_int[told_to_stand] = 0.0

        if p.stand_below > 0:  # a start from standing lifts a pair at once (see _start_phase)
            starting = stepping & self.still
            self.phase[starting] = self._start_phase(self.phase[starting])
            self.still = ~stepping
        period = g["period"]  # (N, 1): scheduled too, a quicker step at speed (fast.period)
        self.phase = np.where(stepping, (self.phase + dt / period[:, 0]) % 1.0, self.phase)
        psi = self.leg_phase()
        stance = psi < p.duty
        lifted = self.stance & ~stance
        self.liftoff[lifted] = self.feet[lifted]
        self.stance = stance

        # stance feet: carried backwards at the commanded speed, plus velocity feedback
        feedback = g["stance_gain"] * error[:, :2] + g["velocity_integral"] * self.v_int
        feedback[:, 1] *= p.lateral_stance_feedback
        drift = v_cmd + feedback
        drift[~stepping] = 0.0  # standing still: the feet stay where they are
        moved = self.feet[..., :2] - drift[:, None, :] * dt
        moved = _yaw_step(moved, -yaw_rate * dt)
        t_stance = period * p.duty
        # swing feet: towards the Raibert touchdown point
        touchdown = _yaw_step(
            self.nominal_xy[None].repeat(len(obs), 0), yaw_rate * t_stance[:, 0] / 2
        )
        touchdown = touchdown + (v * t_stance / 2 + g["raibert_gain"] * (v - v_cmd))[:, None, :]
        if p.centring_gain > 0:
            actual = legs(self.geometry, obs[:, _S["joint_position"]]).feet[..., :2]
            drift_y = (actual[..., 1] - self.nominal_xy[:, 1]).mean(axis=1)  # whole pattern
            touchdown[..., 1] -= p.centring_gain * drift_y[:, None]
        s = np.clip((psi - p.duty) / (1.0 - p.duty), 0.0, 1.0)
        t_swing = period * (1.0 - p.duty)
        ground = -drift[:, None, :] * t_swing[:, :, None]

        # where the swing path starts and ends in height: the kinematic stance's ground, or in
        # force mode from the lifted foot down to the ground below the measured base height
        floor = None
        if p.stance_mode == "force":
            floor = self.robot.foot_radius - obs[:, _S["base_height"]]  # (N, 1)
        heave = np.einsum("nj,nj->n", to_level[:, 2], obs[:, _S["linear_velocity"]])
        landing = None  # late-swing lift per leg: the hips' fall speed (heave and pitch rate),
        if np.any(g["landing_gain"]):  # for a falling body brings the ground up to a swing foot
            pitch_rate = obs[:, _S["angular_velocity"]][:, 1:2]
            landing = g["landing_gain"] * (heave[:, None] - pitch_rate * self.nominal_xy[:, 0])

        def swing_path(at: np.ndarray, clip: bool = True) -> np.ndarray:
            path = self._swing_path(at, self.liftoff, ground, touchdown, stance, g, clip, floor)
            if landing is not None:
                late = np.clip((np.clip(at, 0.0, 1.0) - 0.5) / 0.2, 0.0, 1.0) * ~stance
                path[..., 2] -= landing * late
            return path

        swing = swing_path(s)
        if p.stance_mode == "force":  # stance feet are where they are: lift-off starts there
            q_now, qd_now = obs[:, _S["joint_position"]], obs[:, _S["joint_velocity"]][:, :12]
            moved = np.einsum("nij,nkj->nki", to_level, legs(self.geometry, q_now).feet)
        self.feet[..., :2] = np.where(stance[..., None], moved[..., :2], swing[..., :2])
        self.feet[..., 2] = swing[..., 2]
        if p.stance_mode == "force":
            self.feet[..., 2] = np.where(stance, moved[..., 2], swing[..., 2])

        # Targets for a level body (base frame = level frame), rotated against the measured roll
        # and pitch: stance legs then push the low side up. Placing the feet on the tilted
        # ground instead would hold any tilt the body has, which a diagonal pair cannot correct.
        omega = obs[:, _S["angular_velocity"]]
        tilt = np.zeros_like(rpy)
        tilt[:, :2] = -(p.attitude_gain * rpy[:, :2] + g["attitude_damping"] * omega[:, :2])
        untilt = to_level if p.stance_mode == "force" else _rp_matrix(tilt)
        q = leg_ik(self.robot, np.einsum("nji,nkj->nki", untilt, self.feet))
        swinging = np.repeat(~stance, 3, axis=1)
        tilted = np.any(g["swing_pitch_gain"] != p.attitude_gain)  # swing feet their own way
        if p.stance_mode == "position" and tilted:
            tilt[:, 1] = -(g["swing_pitch_gain"][:, 0] * rpy[:, 1])
            tilt[:, 1] -= g["attitude_damping"][:, 0] * omega[:, 1]
            untilt = _rp_matrix(tilt)
            swung = leg_ik(self.robot, np.einsum("nji,nkj->nki", untilt, self.feet))
            q = np.where(swinging, swung, q)
        if np.any(g["swing_feedforward"]):
            # the path's derivatives by central differences in the clock, continued past lift-off
            # and touchdown (clipped there, the differences gave one-step spikes of ~5 rad)
            ds = dt / t_swing  # one control step of the clock, in swing phase
            near = [
                leg_ik(
                    self.robot,
                    np.einsum("nji,nkj->nki", untilt, swing_path(s + k * ds, clip=False)),
                )
                for k in (-1.0, 1.0)
            ]
            qd, qdd = joint_path_derivatives(q, near[0], near[1], dt)
            torque = np.tile(np.asarray(p.swing_inertia, dtype=float), 4) * qdd + self.kd * qd
            # within what the drive can give: where the path runs through the IK's edge of reach
            # (a collapsed robot, measured under the paper's randomisation) its differences
            # asked 40,000-200,000 rad/s^2, and 5-30 rad targets went to the drives
            offset = np.clip(torque, -self.torque_limit, self.torque_limit) / self.kp
            if p.swing_feedforward_fade > 0:
                fade = np.clip(np.minimum(s, 1.0 - s) / p.swing_feedforward_fade, 0.0, 1.0)
                swinging = swinging * np.repeat(fade, 3, axis=1)
            q = q + g["swing_feedforward"] * offset * swinging
        if p.stance_mode == "force" and p.liftoff_damping_fade > 0:
            # the drive's damping on the measured joint speeds paid for into the lift, fading
            # out over that share of the swing: the stance's speed carried on, not braked
            fade = np.clip(1.0 - s / p.liftoff_damping_fade, 0.0, 1.0) * ~stance
            q = q + self.kd * qd_now / self.kp * np.repeat(fade, 3, axis=1)
        if p.stance_mode == "force":
            held = self._force_stance(
                obs, rpy, q_now, qd_now, psi, stepping, to_level, heave, error, g
            )
            return np.where(np.repeat(stance, 3, axis=1), held, q)
        share = self._load_share(psi)
        pushed = error[:, 1:] + p.force_integral * self.f_int  # lateral, yaw rate
        force = stance_forces(p, share, pushed, self.feet[..., :2], self.v_ref[:, 0])
        force[..., 2] += p.gravity_compensation * self.weight * share
        if np.any(force):
            q = q + force_offset(self.geometry, q, force, to_level, self.kp)
        return q

    def _force_stance(
        self,
        obs: np.ndarray,
        rpy: np.ndarray,
        q: np.ndarray,
        qd: np.ndarray,
        psi: np.ndarray,
        stepping: np.ndarray,
        to_level: np.ndarray,
        heave: np.ndarray,
        error: np.ndarray,
        g: dict[str, np.ndarray],
    ) -> np.ndarray:
        """(N, 12) targets with which every stance leg pushes its share of the body wrench
        (``stance_mode: force``, gcpo_cli/control/balance.py); ``self.feet`` holds the stance
        feet where they are. A load that reaches zero before lift-off leaves the leg unloaded
        and still when its swing starts."""
        b = self.balance
        load = self._load(psi, b.unload_lead / g["period"])
        load[~stepping] = 1.0  # standing still: on all four feet, not a frozen diagonal
        share = load / np.maximum(load.sum(axis=1, keepdims=True), 1e-6)
        height = balance.adapted_height(b, self.p.height, self.h_int, TUNED_GRAVITY)
        height_error = height - obs[:, _S["base_height"]][:, 0]
        if b.height_integral > 0:  # its share at most the weight again
            bound = TUNED_GRAVITY / b.height_integral
            self.h_int = np.clip(self.h_int + height_error * self.dt, -bound, bound)
        wrench = body_wrench(
            b,
            self.robot.total_mass,
            self.inertia,
            TUNED_GRAVITY,
            height_error,
            self.h_int,
            heave,
            rpy,
            obs[:, _S["angular_velocity"]],
            error[:, :2],
            self.v_int,
            error[:, 2],
            self.f_int[:, 1],
        )
        return wrench_targets(
            b, self.geometry, wrench, self.feet, share, load, q, qd, to_level, self.kp, self.kd
        )

    def _swing_path(
        self,
        s: np.ndarray,
        liftoff: np.ndarray,
        ground: np.ndarray,
        touchdown: np.ndarray,
        stance: np.ndarray,
        gains: dict[str, np.ndarray],
        clip: bool = True,
        floor: np.ndarray | None = None,
    ) -> np.ndarray:
        """(N, 4, 3) swing-foot targets at swing phases ``s`` (N, 4; clipped to [0, 1]; stance
        feet get the stance height; ``clip=False`` continues the path beyond them, for its
        derivatives at the ends): a cubic Hermite in x-y from the ``liftoff`` point to
        touchdown, leaving and meeting the ground at the stance feet's speed ``ground`` (per
        swing) so that a landing foot is not stopped dead by the ground, and a cosine lift to
        ``clearance`` (``swing_profile``: cosine), or both with zero acceleration at the ends
        (smooth); ``clearance`` is among the scheduled ``gains`` (TrotParams.scheduled). The
        lift is above the kinematic stance's ground, or with ``floor`` (N, 1), the ground's
        height below the base, above a line from the lifted foot's height to it."""
        s = np.clip(s, 0.0, 1.0) if clip else s
        lift_shape, xy_shape = SWING_PROFILES[self.p.swing_profile]
        xy = XY_PATHS[xy_shape](s[..., None], liftoff[..., :2], ground, touchdown)
        lift = LIFTS[lift_shape](s, gains["clearance"])
        blend = s**2 * (3.0 - 2.0 * s)  # smoothstep: no speed at lift-off and touchdown
        if self.p.touchdown_depth:  # aimed below the ground, so that a late foot lands on time
            lift = lift - self.p.touchdown_depth * blend
        if floor is None:
            z = np.where(stance, 0.0, lift) - self._foot_centre_height
        else:
            start = liftoff[..., 2]
            z = np.where(stance, start, lift + (start + (floor - start) * blend))
        return np.concatenate([xy, z[..., None]], axis=-1)

    def _stepping(self, cmd: np.ndarray) -> np.ndarray:
        """(N,) whether the clock advances: always, unless stand_below is set, the command is
        zero, the ramped command has fallen below stand_below and all four feet are down (the
        pairs' stances overlap for duty - 0.5 of each half period)."""
        if self.p.stand_below <= 0:
            return np.ones(len(cmd), dtype=bool)
        still = (np.abs(cmd).max(axis=1) == 0) & (
            np.abs(self.v_ref).max(axis=1) < self.p.stand_below
        )
        all_down = (self.phase % 0.5) < (self.p.duty - 0.5)
        return ~(still & all_down)

    def _start_phase(self, phase: np.ndarray) -> np.ndarray:
        """The next lift-off from an all-feet-down phase: the end of the pairs' overlap. Waiting
        there for the clock would make the start a matter of time no observation shows (a
        clone of such data stood on when a command came); lifting at once makes it a function
        of the state: standing, and a command."""
        overlap = self.p.duty - 0.5
        return np.where(phase % 1.0 < 0.5, overlap, 0.5 + overlap)

    def _load_share(self, psi: np.ndarray) -> np.ndarray:
        """Each foot's share of the weight, (N, 4): ramps in and out over the double-support
        overlap of the two pairs, so the load moves between them without a jolt."""
        load = self._load(psi)
        return load / np.maximum(load.sum(axis=1, keepdims=True), 1e-6)

    def _load(self, psi: np.ndarray, early: np.ndarray | float = 0.0) -> np.ndarray:
        """(N, 4) in [0, 1]: 0 in swing, ramping to 1 over the overlap after touchdown and back
        to 0 over the overlap before lift-off, or ``early`` (phase) before it."""
        ramp = max(self.p.duty - 0.5, 1e-3)
        out = np.maximum(ramp - early, 1e-3)
        return np.clip(np.minimum(psi / ramp, (self.p.duty - early - psi) / out), 0.0, 1.0)
