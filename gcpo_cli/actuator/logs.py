"""Drive logs on disk: the documented format for a user's real logs and for collected data.

One row per sample and joint (long format), CSV or parquet, columns

    time_s            s, increasing within a segment and joint, one fixed rate for the whole log
    joint             one of the robot's joint names (LF_HAA ... RH_KFE)
    desired_position  rad, the target sent to the drive
    position          rad, measured
    velocity          rad/s, measured
    torque            Nm, measured
    segment           optional integer: rows of different segments are not continuous in time

All 12 joints are sampled at the same instants. A log at another rate than the control step is
resampled to it by linear interpolation. Rows are counted from 1 after the header in errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from gcpo_cli.errors import GcpoError, first_line
from gcpo_cli.robot import JOINT_NAMES
from gcpo_cli.runs import atomic_write

SIGNALS = ("desired_position", "position", "velocity", "torque")
COLUMNS = ("time_s", "joint", *SIGNALS)
RATE_TOLERANCE = 0.01  # relative spread of the sample spacing accepted as one rate


@dataclass
class DriveSegment:
    """One continuous stretch of drive data at the control rate, (T, 12) per signal."""

    desired_position: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray

    def __len__(self) -> int:
        return len(self.torque)


def write_log(path: Path, segments: list[DriveSegment], dt: float) -> None:
    """Write segments in the documented format (atomically)."""
    parts = []
    for k, seg in enumerate(segments):
        t = np.arange(len(seg)) * dt
        parts.append(
            pd.DataFrame(
                {
                    "segment": np.full(len(seg) * 12, k),
                    "time_s": np.repeat(t, 12),
                    "joint": np.tile(JOINT_NAMES, len(seg)),
                    **{s: getattr(seg, s).reshape(-1) for s in SIGNALS},
                }
            )
        )
    table = pd.concat(parts, ignore_index=True)
    atomic_write(path, lambda p: table.to_parquet(p, index=False))


def _fail(path: Path, row: int | None, column: str, problem: str) -> GcpoError:
    where = f"row {row + 1}, column '{column}'" if row is not None else f"column '{column}'"
    return GcpoError(f"{path}: {where}: {problem}")


def read_log(path: str | Path, dt: float, rate_hz: float | None = None) -> list[DriveSegment]:
    """Read and check a drive log; resample it to the control step ``dt`` where needed."""
    path = Path(path)
    if not path.is_file():
        raise GcpoError(f"fit_actuator.logs: no drive log at '{path}'")
    if path.suffix not in (".csv", ".parquet"):
        raise GcpoError(f"fit_actuator.logs: '{path}' is neither a .csv nor a .parquet file")
    try:
        table = pd.read_csv(path) if path.suffix == ".csv" else pd.read_parquet(path)
    except Exception as exc:  # not CSV/parquet at all, or cut short
        raise GcpoError(f"fit_actuator.logs: '{path}' cannot be read ({first_line(exc)})") from None
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        raise GcpoError(
            f"{path}: missing column(s) {', '.join(missing)}; expected {', '.join(COLUMNS)}"
            " (and optionally segment)"
        )
    for column in ("time_s", *SIGNALS):
        values = pd.to_numeric(table[column], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            raise _fail(
                path, int(bad[0]), column, f"{table[column].iloc[bad[0]]!r}, expected a number"
            )
        table[column] = values
    unknown = np.flatnonzero(~table["joint"].isin(JOINT_NAMES).to_numpy())
    if len(unknown):
        raise _fail(
            path,
            int(unknown[0]),
            "joint",
            f"{table['joint'].iloc[unknown[0]]!r} is not one of {', '.join(JOINT_NAMES)}",
        )
    if "segment" not in table.columns:
        table["segment"] = 0
    log_dt = _sample_spacing(path, table, rate_hz)
    segments = []
    for _, part in table.groupby("segment", sort=False):
        segments.append(_to_control_rate(path, part, log_dt, dt))
    return segments


def _sample_spacing(path: Path, table: pd.DataFrame, rate_hz: float | None) -> float:
    """The one sample spacing of the log, checked row by row."""
    spacing = None
    for (_, joint), part in table.groupby(["segment", "joint"], sort=False):
        t = part["time_s"].to_numpy()
        step = np.diff(t)
        back = np.flatnonzero(step <= 0)
        if len(back):
            row = int(part.index[back[0] + 1])
            raise _fail(
                path,
                row,
                "time_s",
                f"time does not increase for {joint} ({t[back[0]]} then {t[back[0] + 1]})",
            )
        if len(step) == 0:
            continue
        spacing = float(np.median(step)) if spacing is None else spacing
        off = np.flatnonzero(np.abs(step - spacing) > RATE_TOLERANCE * spacing)
        if len(off):
            row = int(part.index[off[0] + 1])
            raise _fail(
                path,
                row,
                "time_s",
                f"mixed rates: a step of {step[off[0]]:.6g} s where "
                f"the log runs at {spacing:.6g} s ({1 / spacing:.6g} Hz)",
            )
    if spacing is None:
        raise GcpoError(f"{path}: column 'time_s': fewer than two samples per joint")
    if rate_hz is not None and abs(1.0 / spacing - rate_hz) > RATE_TOLERANCE * rate_hz:
        raise GcpoError(
            f"fit_actuator.log_rate_hz = {rate_hz}: '{path}' is sampled at "
            f"{1 / spacing:.6g} Hz (column 'time_s')"
        )
    return spacing


def _to_control_rate(path: Path, part: pd.DataFrame, log_dt: float, dt: float) -> DriveSegment:
    by_joint = {j: g for j, g in part.groupby("joint", sort=False)}
    absent = [j for j in JOINT_NAMES if j not in by_joint]
    if absent:
        raise _fail(
            path,
            int(part.index[0]),
            "joint",
            f"segment {part['segment'].iloc[0]} has no "
            f"samples of {', '.join(absent)}; all 12 joints are needed",
        )
    t = by_joint[JOINT_NAMES[0]]["time_s"].to_numpy()
    for j in JOINT_NAMES[1:]:
        tj = by_joint[j]["time_s"].to_numpy()
        if len(tj) != len(t) or np.abs(tj - t).max() > 0.1 * log_dt:
            raise _fail(
                path,
                int(by_joint[j].index[0]),
                "time_s",
                f"{j} is not sampled at the same instants as {JOINT_NAMES[0]}",
            )
    resample = abs(log_dt - dt) > RATE_TOLERANCE * dt
    grid = np.arange(t[0], t[-1] + 1e-9, dt) if resample else t
    signals = {}
    for s in SIGNALS:
        cols = [by_joint[j][s].to_numpy() for j in JOINT_NAMES]
        signals[s] = np.column_stack([np.interp(grid, t, c) for c in cols] if resample else cols)
    return DriveSegment(**signals)
