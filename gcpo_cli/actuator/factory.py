"""The environment's actuator from the ``actuator`` config group: pd, sea or net."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from gcpo_cli.actuator.analytic import IdealPD, SeaDrive, SeaParams
from gcpo_cli.errors import GcpoError, require

TYPES = ("pd", "sea", "net")


def check(act: Mapping) -> None:
    """Config errors before anything runs, the missing-network case included."""
    kind = act.get("type")
    require(kind in TYPES, "actuator.type", kind, f"one of {list(TYPES)}")
    if kind == "sea":
        try:
            p = SeaParams.from_config(act)
        except TypeError as err:
            raise GcpoError(f"actuator: {err}") from None
        require(p.delay_steps >= 0, "actuator.delay_steps", p.delay_steps, "an integer >= 0")
        require(p.bandwidth_hz > 0, "actuator.bandwidth_hz", p.bandwidth_hz, "> 0 Hz")
        require(
            0 < p.full_torque_speed < p.max_speed,
            "actuator.full_torque_speed",
            p.full_torque_speed,
            f"in (0, max_speed={p.max_speed}) rad/s",
        )
    scale = act.get("position_gain_scale")
    if scale is not None:
        ok = len(scale) == 12 and all(0 < float(v) <= 10 for v in scale)
        require(ok, "actuator.position_gain_scale", scale, "12 factors in (0, 10], one per joint")
    if kind == "net" and not Path(str(act.get("path"))).is_file():
        stem = Path(str(act.get("path"))).stem
        raise GcpoError(
            f"actuator.path: no actuator network at '{act.get('path')}'; fit one with "
            f"'gcpo fit-actuator fit_actuator.name={stem}' (writes data/actuator/{stem}.pt)"
        )


def make_actuator(act: Mapping, num_envs: int):
    """IdealPD, SeaDrive or NetActuator for ``num_envs`` instances.

    ``position_gain_scale`` (12 factors, optional) weakens or stiffens single drives, as the
    paper's weak-actuator test does (gain 24 instead of 48: factor 0.5). The analytic drives
    scale their kp; the network, which has no gain parameter, sees its position-error inputs
    scaled instead: exact for the proportional part of the drive it learnt, an emulation beyond.
    """
    check(act)
    scale = act.get("position_gain_scale")
    scale = None if scale is None else np.asarray(scale, dtype=float)
    if act["type"] == "pd":
        kp = float(act["kp"])
        return IdealPD(kp if scale is None else kp * scale, float(act["kd"]))
    if act["type"] == "sea":
        params = SeaParams.from_config(act)
        return SeaDrive(
            params if scale is None else replace(params, kp=params.kp * scale), num_envs
        )
    from gcpo_cli.actuator.network import NetActuator  # torch only when the network is used

    return NetActuator(act["path"], num_envs, error_scale=scale)
