"""Ground forces pushed by position-controlled stance feet (``stance_mode: position``).

Through drives at k_p 48 the stance legs are a lateral spring under which the body resonates near
0.7 Hz, so at the gait frequency foot targets moved sideways do not move the body: the kinematic
trot alone turned 0.0 of a 0.5 rad/s command and rolled over at 0.5 m/s lateral on
``actuator=sea``. So the stance feet also push model-based ground forces on top of tracking: a
lateral force and a yaw moment from the (integrated) lateral and yaw-rate errors, shared over
the stance feet by load and fading with the forward command, plus a share of the weight, entered
as the joint offset -J^T F / k_p that makes the PD drives push them. ``controller=trot_omni``
sets them; ``controller=trot`` leaves them off. (``stance_mode: force`` replaces all of this by
a body wrench: gcpo_cli/control/balance.py.)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gcpo_cli.robot.kinematics import Geometry, foot_jacobians

if TYPE_CHECKING:
    from gcpo_cli.control.trot_params import TrotParams


def stance_forces(
    p: TrotParams, share: np.ndarray, pushed: np.ndarray, feet_xy: np.ndarray, forward: np.ndarray
) -> np.ndarray:
    """(N, 4, 3) horizontal ground forces on the stance feet, heading-fixed frame, for the
    (N, 2) lateral and yaw-rate errors ``pushed``: a lateral force k_y e_y shared by load
    ``share`` (N, 4), and a yaw moment k_w e_w as forces along each foot's tangent,
    f_i = w_i M t_i / sum_j w_j |r_j|^2 (t_i = (-y_i, x_i)), which sum to M. The gains fade
    with the ramped ``forward`` command (N,) to ``force_gain_floor`` at ``force_gain_speed``."""
    if p.force_gain_speed > 0:
        fade = np.clip(1.0 - np.abs(forward) / p.force_gain_speed, 0.0, 1.0)
        pushed = pushed * (p.force_gain_floor + (1.0 - p.force_gain_floor) * fade)[:, None]
    force = np.zeros((len(share), 4, 3))
    force[..., 1] = (p.lateral_force_gain * pushed[:, 0])[:, None] * share
    if p.yaw_force_gain:
        arm = np.maximum((share * (feet_xy**2).sum(-1)).sum(1, keepdims=True), 1e-6)
        per = (p.yaw_force_gain * pushed[:, 1])[:, None] * share / arm
        force[..., 0] -= per * feet_xy[..., 1]
        force[..., 1] += per * feet_xy[..., 0]
    return force


def force_offset(
    geometry: Geometry, q: np.ndarray, force: np.ndarray, to_level: np.ndarray, kp: float
) -> np.ndarray:
    """Joint offset -J^T F / k_p that makes the PD drives push the ground forces ``force``
    (N, 4, 3, heading-fixed frame, the ground's force on each foot) on top of tracking:
    with the weight's share it undoes the stance legs' sag."""
    force = np.einsum("nji,nkj->nki", to_level, force)  # into the base frame
    jac = foot_jacobians(geometry, q)
    tau = -np.einsum("nlcj,nlc->nlj", jac, force)
    return tau.reshape(len(q), 12) / kp
