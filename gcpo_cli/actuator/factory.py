"""The environment's actuator from the ``actuator`` config group: pd, sea or net.

The drive model also takes a feed-forward torque, as RaiSim's PD drives do and as the paper
varies it: ``feedforward_gravity`` is the share of the standing robot's gravity load fed forward,
-J^T F per leg at the nominal pose with the weight split evenly over the four feet (a fixed
torque per joint: it does not follow the pose or the contacts).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from gcpo_cli.actuator.analytic import IdealPD, SeaDrive, SeaParams
from gcpo_cli.actuator.checks import check
from gcpo_cli.errors import require
from gcpo_cli.robot.description import TUNED_GRAVITY, RobotDescription
from gcpo_cli.robot.kinematics import Geometry, foot_jacobians


def stance_gravity_torque(robot: RobotDescription) -> np.ndarray:
    """Joint torques (12,) that hold the robot's weight, shared by four feet, at the nominal
    pose: -J^T F per leg with F = m g / 4 upwards (base level), g the one the drives are tuned
    for."""
    jac = foot_jacobians(Geometry.of([robot]), robot.nominal_q[None])[0]  # (4, 3, 3)
    force = np.array([0.0, 0.0, robot.total_mass * TUNED_GRAVITY / 4])
    return -np.einsum("lcj,c->lj", jac, force).reshape(12)


def make_actuator(
    act: Mapping, num_envs: int, robot: RobotDescription | None = None, rows: slice | None = None
):
    """IdealPD, SeaDrive or NetActuator for ``num_envs`` instances.

    ``position_gain_scale`` (optional) weakens or stiffens single drives, as the paper's
    weak-actuator test does (gain 24 instead of 48: factor 0.5): 12 factors for every instance,
    or one row of 12 per instance of the whole batch, of which ``rows`` are this one's (a worker's
    share; default the first ``num_envs``). The analytic drives scale their kp; the network,
    which has no gain parameter, sees its position-error inputs scaled instead: exact for the
    proportional part of the drive it learnt, an emulation beyond.
    """
    check(act)
    scale = gain_scales(act.get("position_gain_scale"), num_envs, rows)
    if act["type"] == "pd":
        kp = float(act["kp"])
        return IdealPD(kp if scale is None else kp * scale, float(act["kd"]))
    if act["type"] == "sea":
        params = SeaParams.from_config(act)
        share = float(act.get("feedforward_gravity", 0.0))
        ff = None
        if share > 0:
            require(robot is not None, "actuator.feedforward_gravity", share, "0 without a robot")
            ff = share * stance_gravity_torque(robot)
        return SeaDrive(
            params if scale is None else replace(params, kp=params.kp * scale), num_envs, ff
        )
    from gcpo_cli.actuator.network import NetActuator  # torch only when the network is used

    return NetActuator(act["path"], num_envs, error_scale=scale)


def gain_scales(scale, num_envs: int, rows: slice | None) -> np.ndarray | None:
    """(num_envs, 12) position-gain factors of ``position_gain_scale`` (None: nominal)."""
    if scale is None:
        return None
    scale = np.asarray(scale, dtype=float)
    if scale.ndim == 1:
        return np.broadcast_to(scale, (num_envs, 12)).copy()
    mine = scale[slice(0, num_envs) if rows is None else rows]
    expected = f"one row per environment: {num_envs} here, of rows {rows}"
    require(len(mine) == num_envs, "actuator.position_gain_scale", f"{len(scale)} rows", expected)
    return mine
