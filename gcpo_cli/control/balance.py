"""Stance forces from a single-rigid-body model, and the joint targets that make PD drives push
them (the trot's ``stance_mode: force``).

The kinematic stance carries the body on the drives' position springs: at k_p 48 a stance knee
sits 0.3-0.4 rad from its target under the weight, and at lift-off 0.2-0.3 rad of that spring
is left wound on a 0.21 kg shank the ground no longer holds (BENCHMARKS.md "Reference
controller": the κ joint-acceleration violations bunch just after lift-off). Here, as in the
balance controllers of Di Carlo et al. 2018 (MIT Cheetah 3) and Bellicoso et al. 2018 (ANYmal),
the stance legs are force sources instead:

- a desired body wrench from PD laws on height, roll, pitch and the commanded planar velocity and
  yaw rate, plus the weight (:func:`body_wrench`);
- shared over the stance feet by their load shares: the forces that make the wrench as nearly
  as they can, each foot's costing in inverse proportion to its share, then clipped to the
  friction cone (:func:`distribute`);
- each stance leg's torque ``tau = -J^T f`` sent through the position drive as the target
  ``q + lead qd + (tau + k_d qd) / k_p`` (:func:`torque_targets`): measured joints plus the
  spring's stretch for that torque, led by the drive's delay.

A load share that ramps to zero before lift-off then unloads the leg before its foot leaves the
ground, and the swing starts from where the foot is. Every input is in the observation.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gcpo_cli.robot import RobotDescription
from gcpo_cli.robot.kinematics import Geometry, cross, foot_jacobians

_MOMENT_ARM = 0.3  # m: moment rows are divided by it, so that forces and moments weigh alike


@dataclass(frozen=True)
class BalanceParams:
    """``controller.balance``: the gains of the body's PD laws, as accelerations per unit error
    (multiplied by the robot's mass and rough inertia), and the force distribution's limits."""

    height_gain: float  # 1/s^2: vertical acceleration per m of height error
    height_damping: float  # 1/s: per m/s of vertical speed
    height_integral: float  # 1/s^3: per m s of integrated height error (its share bounded by g)
    height_adaptation: float  # m: the height target raised by this at the integral's full share
    attitude_gain: float  # 1/s^2: roll/pitch angular acceleration per rad
    attitude_damping: float  # 1/s: per rad/s of roll/pitch rate
    velocity_gain: float  # 1/s: planar acceleration per m/s of velocity error
    velocity_integral: float  # 1/s^2: per m of integrated velocity error
    yaw_gain: float  # 1/s: yaw angular acceleration per rad/s of yaw-rate error
    yaw_integral: float  # 1/s^2: per rad of integrated yaw-rate error
    friction: float  # the friction cone's coefficient the tangential forces are clipped to
    lead: float  # s: the measured joints are led by this much (the drive's delay)
    damping_compensation: float  # share of the drive's damping k_d qd fed forward in stance
    unload_lead: float  # s: a stance foot's load reaches zero this long before its lift-off
    unloaded_damping: float  # share of k_d qd fed forward on a stance leg's unloaded share
    regularisation: float  # e: the cost of a foot's force per unit of 1 / its load share
    torque_weighting: float | None  # None: that cost on |f|; else on |J^T f|, plus this of |f|

    @classmethod
    def of(cls, group: Mapping) -> BalanceParams:
        from gcpo_cli.hydra_configs import from_group

        return group if isinstance(group, cls) else from_group(cls, group, "controller.balance")


def body_inertia(robot: RobotDescription) -> np.ndarray:
    """(3,) a rough diagonal inertia of the whole robot about the base: the base's own, plus each
    leg's mass above its nominal foot, half-way down to it. The PD laws are accelerations; this only
    scales them into moments, so rough is enough."""
    base = robot.inertia(0)[:3]  # ixx, iyy, izz
    leg_mass = (robot.total_mass - robot.mass(0)) / 4
    feet = robot.nominal_feet
    r = feet * np.array([1.0, 1.0, 0.5])
    arm = np.stack(
        [r[:, 1] ** 2 + r[:, 2] ** 2, r[:, 0] ** 2 + r[:, 2] ** 2, (r[:, :2] ** 2).sum(1)]
    )
    return base + leg_mass * arm.sum(axis=1)


def adapted_height(
    b: BalanceParams, height: float, height_integral: np.ndarray, gravity: float
) -> np.ndarray | float:
    """The height target, raised by ``b.height_adaptation`` times the height integral's share
    of the weight, k_i int(e) / g in [0, 1]: what the drives fall short by (about 1 / s_t - 1
    at a torque scale s_t >= 0.5, zero or below on nominal drives). On weak drives straighter
    stance knees need less torque: every fall of the trot under the paper's randomisation was
    at s_t < 0.7, its stance knees asking ~21 N m of drives that gave 17.5-24.5 N m."""
    if b.height_adaptation <= 0:
        return height
    share = np.clip(height_integral * b.height_integral / gravity, 0.0, 1.0)
    return height + b.height_adaptation * share


def body_wrench(
    b: BalanceParams,
    mass: float,
    inertia: np.ndarray,
    gravity: float,
    height_error: np.ndarray,
    height_integral: np.ndarray,
    heave: np.ndarray,
    rpy: np.ndarray,
    omega: np.ndarray,
    velocity_error: np.ndarray,
    velocity_integral: np.ndarray,
    yaw_rate_error: np.ndarray,
    yaw_integral: np.ndarray,
) -> np.ndarray:
    """(N, 6) force and moment on the body, heading-fixed gravity-aligned frame, that the stance
    feet should apply: the weight plus a PID law on the (N,) height error, its integral and the
    heave speed, and PD laws on the (N, 3) roll-pitch-yaw and base rates, the (N, 2) planar
    velocity error and its integral, and the (N,) yaw-rate error and its integral."""
    wrench = np.zeros((len(heave), 6))
    accel = b.velocity_gain * velocity_error + b.velocity_integral * velocity_integral
    wrench[:, :2] = mass * accel
    lift = b.height_gain * height_error + b.height_integral * height_integral
    wrench[:, 2] = mass * (gravity + lift - b.height_damping * heave)
    turn = -(b.attitude_gain * rpy[:, :2] + b.attitude_damping * omega[:, :2])
    wrench[:, 3:5] = inertia[:2] * turn
    wrench[:, 5] = inertia[2] * (b.yaw_gain * yaw_rate_error + b.yaw_integral * yaw_integral)
    return wrench


def distribute(
    b: BalanceParams,
    wrench: np.ndarray,
    feet: np.ndarray,
    share: np.ndarray,
    jacobians: np.ndarray | None = None,
) -> np.ndarray:
    """(N, 4, 3) ground forces on the feet at ``feet`` (N, 4, 3, relative to the base, the
    wrench's frame) that make ``wrench`` (N, 6) as nearly as they can, each foot's force costing
    in inverse proportion to its ``share`` (N, 4) of the load:

        min_f |A f - w|^2 + e sum_i f_i^T M_i f_i / share_i,

    so a foot's force fades with its share and is zero in swing. M_i is the identity, or with
    ``b.torque_weighting`` = lambda and the legs' ``jacobians`` (N, 4, 3, 3: foot coordinates in
    the wrench's frame by joints) J_i J_i^T / (tr / 3) + lambda I: the cost of the joint torques
    the force takes. On two diagonal feet the wrench leaves a squeeze along the diagonal free, and
    the identity chose none of it; the torque cost chooses the squeeze that unloads the knees
    (the stance knees at 0.5 m/s: 25-31 N m, 15-20 with lambda 0.05, measured). (A least-norm
    split, f = W A^T (A W A^T)^-1 w, asked an unloading foot for the moment its diagonal pair
    cannot make about its own line: 40 N at 5 % of the load, measured, and a knee torque jump at
    lift-off.) Then the normal force is kept >= 0 and the tangential within the friction cone."""
    n = len(wrench)
    grasp = np.zeros((n, 6, 4, 3))  # the wrench of a unit force at each foot
    eye = np.eye(3)
    grasp[:, :3] = eye[None, :, None, :]
    for k in range(3):
        grasp[:, 3:, :, k] = np.moveaxis(cross(feet, np.broadcast_to(eye[k], feet.shape)), -1, 1)
    grasp[:, 3:] /= _MOMENT_ARM
    grasp = grasp.reshape(n, 6, 12)
    target = wrench.copy()
    target[:, 3:] /= _MOMENT_ARM
    weight = np.repeat(share, 3, axis=1)
    cost = np.where(weight > 0, b.regularisation / np.maximum(weight, 1e-12), 1e9)
    blocks = np.eye(12)[None]  # M_i = I
    if b.torque_weighting is not None:
        if jacobians is None:
            raise ValueError("distribute: torque_weighting needs the legs' Jacobians")
        metric = np.einsum("nlkj,nlmj->nlkm", jacobians, jacobians)
        metric = metric / (np.trace(metric, axis1=2, axis2=3)[..., None, None] / 3)
        metric = metric + b.torque_weighting * np.eye(3)
        blocks = np.zeros((n, 4, 3, 4, 3))
        for leg in range(4):
            blocks[:, leg, :, leg, :] = metric[:, leg]
        blocks = blocks.reshape(n, 12, 12)
    system = np.einsum("nji,njk->nik", grasp, grasp) + cost[:, :, None] * blocks
    rhs = np.einsum("nji,nj->ni", grasp, target)
    force = np.linalg.solve(system, rhs[..., None])[..., 0].reshape(n, 4, 3)
    force[share <= 0] = 0.0  # a swing foot carries nothing, not a 1e-9 share of it
    force[..., 2] = np.maximum(force[..., 2], 0.0)
    tangential = np.linalg.norm(force[..., :2], axis=-1)
    cap = b.friction * force[..., 2]
    force[..., :2] *= (np.minimum(tangential, cap) / np.maximum(tangential, 1e-9))[..., None]
    return force


def torque_targets(
    q: np.ndarray, qd: np.ndarray, tau: np.ndarray, kp: float, kd: float, lead: float
) -> np.ndarray:
    """(N, 12) position targets for which a PD drive tau = k_p (q* - q) - k_d qd pushes ``tau``:
    the joints ``lead`` seconds on at their speed, plus the spring's stretch for that torque."""
    return q + lead * qd + (tau + kd * qd) / kp


def wrench_targets(
    b: BalanceParams,
    geometry: Geometry,
    wrench: np.ndarray,
    feet: np.ndarray,
    share: np.ndarray,
    load: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    to_level: np.ndarray,
    kp: float,
    kd: float,
) -> np.ndarray:
    """(N, 12) targets with which the stance legs push ``wrench`` (heading-fixed, gravity-aligned
    frame ``to_level``): split over the ``feet`` by ``share`` (:func:`distribute`, on the joint
    torques when ``torque_weighting`` is set), each leg's tau = -J^T f through
    :func:`torque_targets`. The measured joint speeds count by ``load`` (N, 4): none at
    lift-off, so that the swing path starts at the joints without their speed; but with
    ``b.unloaded_damping`` the drive's damping on them is paid for on the unloaded share too.
    Without it an unloading hind knee, opening at ~1.5 rad/s as the body passes over its foot,
    was braked by the drive's damping (~2.5 N m) and the freed shank reversed in one step at
    lift-off (~340 rad/s², half of all lift-offs over the κ limit, measured at 0.5 m/s)."""
    jacobians = foot_jacobians(geometry, q)  # base frame
    levelled = None  # the Jacobians in the wrench's frame, for the torque-weighted split
    if b.torque_weighting is not None:
        levelled = np.einsum("nkc,nlcj->nlkj", to_level, jacobians)
    force = distribute(b, wrench, feet, share, levelled)
    force = np.einsum("nji,nkj->nki", to_level, force)  # into the base frame
    tau = -np.einsum("nlcj,nlc->nlj", jacobians, force)
    leg_speed = qd * np.repeat(load, 3, axis=1)
    targets = torque_targets(
        q, leg_speed, tau.reshape(len(q), 12), kp, kd * b.damping_compensation, b.lead
    )
    if b.unloaded_damping > 0:  # the drive's damping paid for on the unloaded share too
        targets = targets + b.unloaded_damping * kd * (qd - leg_speed) / kp
    return targets
