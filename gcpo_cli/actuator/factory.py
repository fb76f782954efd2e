"""The environment's actuator from the ``actuator`` config group: pd, sea or net."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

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
    if kind == "net" and not Path(str(act.get("path"))).is_file():
        stem = Path(str(act.get("path"))).stem
        raise GcpoError(
            f"actuator.path: no actuator network at '{act.get('path')}'; fit one with "
            f"'gcpo fit-actuator fit_actuator.name={stem}' (writes data/actuator/{stem}.pt)"
        )


def make_actuator(act: Mapping, num_envs: int):
    """IdealPD, SeaDrive or NetActuator for ``num_envs`` instances."""
    check(act)
    if act["type"] == "pd":
        return IdealPD(float(act["kp"]), float(act["kd"]))
    if act["type"] == "sea":
        return SeaDrive(SeaParams.from_config(act), num_envs)
    from gcpo_cli.actuator.network import NetActuator  # torch only when the network is used

    return NetActuator(act["path"], num_envs)
