"""Drive logs on disk: the documented format for a user's real logs and for collected data.

One row per sample and joint (long format), CSV or parquet, columns

    time_s            s, increasing within a segment and joint
    joint             one of the robot's joint names (LF_HAA ... RH_KFE)
    desired_position  rad, the target sent to the drive
    position          rad, measured
    velocity          rad/s, measured
    torque            Nm, measured
    segment           optional integer: rows of different segments are not continuous in time

A log may hold any non-empty subset of the 12 joints (one drive on a test bench is enough).
Each joint is its own series: sampled at its own fixed rate and instants, which other joints
need not share. A joint at another rate than the control step is resampled to it by linear
interpolation on its own grid. Rows are counted from 1 after the header in errors.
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
    """One continuous stretch of collected drive data at the control rate, (T, 12) per signal."""

    desired_position: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray

    def __len__(self) -> int:
        return len(self.torque)


@dataclass
class DriveSeries:
    """One joint's continuous stretch at the control rate, (T,) per signal. ``time`` counts from
    the start of its segment (``source``, unique over all logs), so that series of one segment
    share their time blocks in the validation split whatever instants each was sampled at."""

    joint: int
    source: int
    time: np.ndarray
    desired_position: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray

    def __len__(self) -> int:
        return len(self.torque)


def segment_series(segments: list[DriveSegment], dt: float) -> list[DriveSeries]:
    """Collected segments as per-joint series (all 12 joints, one segment a source)."""
    return [
        DriveSeries(j, k, np.arange(len(seg)) * dt, *(getattr(seg, s)[:, j] for s in SIGNALS))
        for k, seg in enumerate(segments)
        for j in range(12)
    ]


def write_log(path: Path, segments: list[DriveSegment], dt: float) -> None:
    """Write collected segments in the documented format (atomically)."""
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


def read_logs(paths: list[str], dt: float, rate_hz: float | None = None) -> list[DriveSeries]:
    """Every log's series, each file's segments sources of their own."""
    series: list[DriveSeries] = []
    for path in paths:
        series += read_log(
            path, dt, rate_hz, first_source=1 + max((s.source for s in series), default=-1)
        )
    return series


def read_log(
    path: str | Path, dt: float, rate_hz: float | None = None, first_source: int = 0
) -> list[DriveSeries]:
    """Read and check one drive log; resample each joint to the control step ``dt`` where
    needed. Its segments are numbered from ``first_source``."""
    path = Path(path)
    table = _read_table(path)
    if "segment" not in table.columns:
        table["segment"] = 0
    spacing = _sample_spacing(path, table, rate_hz)
    series = []
    for source, (_, part) in enumerate(table.groupby("segment", sort=False), first_source):
        start = float(part["time_s"].min())
        for joint, rows in part.groupby("joint", sort=False):
            series.append(_to_control_rate(rows, joint, source, start, spacing[joint], dt))
    return series


def _read_table(path: Path) -> pd.DataFrame:
    """The log's rows, every column checked: present, numbers finite, joints known, not empty."""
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
    if table.empty:
        raise _fail(
            path,
            0,
            "joint",
            f"no samples; expected rows of one or more of {', '.join(JOINT_NAMES)}",
        )
    table = table.reset_index(drop=True)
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
    return table


def _sample_spacing(path: Path, table: pd.DataFrame, rate_hz: float | None) -> dict[str, float]:
    """Each joint's one sample spacing (over all segments of the log), checked row by row."""
    spacing: dict[str, float] = {}
    for (_, joint), part in table.groupby(["segment", "joint"], sort=False):
        t = part["time_s"].to_numpy()
        step = np.diff(t)
        back = np.flatnonzero(step <= 0)
        if len(back):
            raise _fail(
                path,
                int(part.index[back[0] + 1]),
                "time_s",
                f"time does not increase for {joint} ({t[back[0]]} then {t[back[0] + 1]})",
            )
        if len(step) == 0:
            raise _fail(
                path,
                int(part.index[0]),
                "time_s",
                f"a single sample of {joint} in segment {part['segment'].iloc[0]}; "
                "a series needs two or more",
            )
        spacing.setdefault(joint, float(np.median(step)))
        off = np.flatnonzero(np.abs(step - spacing[joint]) > RATE_TOLERANCE * spacing[joint])
        if len(off):
            raise _fail(
                path,
                int(part.index[off[0] + 1]),
                "time_s",
                f"mixed rates: a step of {step[off[0]]:.6g} s where "
                f"{joint} runs at {spacing[joint]:.6g} s ({1 / spacing[joint]:.6g} Hz)",
            )
    for joint, s in spacing.items():
        if rate_hz is not None and abs(1.0 / s - rate_hz) > RATE_TOLERANCE * rate_hz:
            raise GcpoError(
                f"fit_actuator.log_rate_hz = {rate_hz}: {joint} in '{path}' is sampled at "
                f"{1 / s:.6g} Hz (column 'time_s')"
            )
    return spacing


def _to_control_rate(
    rows: pd.DataFrame, joint: str, source: int, start: float, log_dt: float, dt: float
) -> DriveSeries:
    """One joint's rows of one segment on its own control-rate grid, from its first sample."""
    t = rows["time_s"].to_numpy()
    resample = abs(log_dt - dt) > RATE_TOLERANCE * dt
    grid = np.arange(t[0], t[-1] + 1e-9, dt) if resample else t
    signals = [
        np.interp(grid, t, rows[s].to_numpy()) if resample else rows[s].to_numpy() for s in SIGNALS
    ]
    return DriveSeries(JOINT_NAMES.index(joint), source, grid - start, *signals)
