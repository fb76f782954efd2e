"""The ``actuator`` config group checked before anything runs: pd, sea or net.

Apart from the factory so that the network's loader can give the same missing-file error
without the factory (which imports the network, and torch, only when one is used).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from gcpo_cli.actuator.analytic import SeaParams
from gcpo_cli.errors import GcpoError, require

TYPES = ("pd", "sea", "net")


def check(act: Mapping) -> None:
    """Config errors before anything runs, the missing-network case included."""
    kind = act.get("type")
    require(kind in TYPES, "actuator.type", kind, f"one of {list(TYPES)}")
    if kind == "sea":
        p = SeaParams.from_config(act)
        require(p.delay_steps >= 0, "actuator.delay_steps", p.delay_steps, "an integer >= 0")
        require(p.bandwidth_hz > 0, "actuator.bandwidth_hz", p.bandwidth_hz, "> 0 Hz")
        require(
            0 < p.full_torque_speed < p.max_speed,
            "actuator.full_torque_speed",
            p.full_torque_speed,
            f"in (0, max_speed={p.max_speed}) rad/s",
        )
        ff = act.get("feedforward_gravity", 0.0)
        ok = isinstance(ff, int | float) and 0.0 <= ff <= 2.0
        require(ok, "actuator.feedforward_gravity", ff, "a share in [0, 2]")
    scale = act.get("position_gain_scale")
    if scale is not None:
        try:
            arr = np.asarray(scale, dtype=float)
            in_range = bool(((arr > 0) & (arr <= 10)).all())
            ok = arr.ndim in (1, 2) and arr.shape[-1] == 12 and in_range
        except (TypeError, ValueError):  # ragged rows, or not numbers
            ok = False
        expected = "12 factors in (0, 10], one per joint, or a row of 12 per environment"
        require(ok, "actuator.position_gain_scale", scale, expected)
    if kind == "net" and not Path(str(act.get("path"))).is_file():
        stem = Path(str(act.get("path"))).stem
        raise GcpoError(
            f"actuator.path: no actuator network at '{act.get('path')}'; fit one with "
            f"'gcpo fit-actuator fit_actuator.name={stem}' (writes data/actuator/{stem}.pt)"
        )
