"""Fixed controllers: hold the nominal stance, or replay joint targets from a file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from gcpo_cli.env.layout import obs_slices
from gcpo_cli.errors import GcpoError
from gcpo_cli.robot import JOINT_NAMES

_Q = obs_slices()["joint_position"]


class StandController:
    """Joint targets at the nominal pose, plus optional integral action on the joint error.

    With ``integral_gain = 0`` this is the plain PD hold; a positive gain removes the sag an
    ideal PD actuator shows under the robot's weight.
    """

    def __init__(self, nominal_q: np.ndarray, num_envs: int, dt: float, integral_gain: float):
        self.nominal = np.asarray(nominal_q, dtype=float)
        self.gain, self.dt = integral_gain, dt
        self.offset = np.zeros((num_envs, len(self.nominal)))

    def reset(self, env_ids: np.ndarray) -> None:
        self.offset[env_ids] = 0.0

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self.gain > 0:
            self.offset += self.gain * self.dt * (self.nominal - obs[:, _Q])
        return self.nominal + self.offset


class ReplayController:
    """Joint targets read from a table with one column per joint, one row per control step."""

    def __init__(self, path: str | Path, num_envs: int) -> None:
        self.targets = load_targets(path)
        self.t = np.zeros(num_envs, dtype=int)

    def reset(self, env_ids: np.ndarray) -> None:
        self.t[env_ids] = 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        rows = self.targets[np.minimum(self.t, len(self.targets) - 1)]
        self.t += 1
        return rows


def load_targets(path: str | Path) -> np.ndarray:
    """(T, 12) joint targets from parquet or CSV; the error names the file and what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise GcpoError(f"rollout.targets_file: file '{path}' does not exist")
    if path.suffix == ".parquet":
        table = pd.read_parquet(path)
    elif path.suffix == ".csv":
        table = pd.read_csv(path)
    else:
        raise GcpoError(f"rollout.targets_file: '{path}' is neither .parquet nor .csv")
    missing = [j for j in JOINT_NAMES if j not in table.columns]
    if missing:
        raise GcpoError(
            f"rollout.targets_file: '{path}' lacks columns {missing}; "
            f"expected one column per joint: {list(JOINT_NAMES)}"
        )
    values = table[list(JOINT_NAMES)].to_numpy(dtype=float)
    if len(values) == 0:
        raise GcpoError(f"rollout.targets_file: '{path}' has no rows")
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        row, col = bad[0]
        raise GcpoError(
            f"rollout.targets_file: '{path}' row {row} column "
            f"{JOINT_NAMES[col]} is not a finite number"
        )
    return values
