"""Reference datasets on disk: named columns in the environment's order, checked on load.

A dataset is ``<name>.parquet`` (one row per control step and environment: bookkeeping columns,
the 109 observation columns named by ``env.layout.obs_names``, the 12 action columns a* — the
label, the controller's clean joint targets — the 12 ``executed_`` columns, the targets the
drives actually got, a* plus the injected noise of DART when ``gen_reference.action_noise`` is
on, and the 4 ``contact_after_`` columns, each foot on the ground after the step) plus
``<name>.json`` beside it (resolved config, robot digest, seed, schedule, statistics). Loading
checks the columns and the robot digest against the environment, so a change of layout or robot
fails with a message instead of silently training on the wrong numbers.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pandas as pd

from gcpo_cli.env.layout import obs_names
from gcpo_cli.errors import GcpoError, first_line
from gcpo_cli.robot import JOINT_NAMES
from gcpo_cli.robot.names import LEG_NAMES
from gcpo_cli.runs import atomic_write, write_json

META_COLUMNS = ["env", "episode", "step", "time_s", "segment"]
ACTION_COLUMNS = [f"target_{j}" for j in JOINT_NAMES]
EXECUTED_COLUMNS = [f"executed_{j}" for j in JOINT_NAMES]
CONTACT_COLUMNS = [f"contact_after_{leg}" for leg in LEG_NAMES]  # the simulator's, after the step
LAYOUT_VERSION = 3  # 2: the executed targets beside the labels; 3: the feet's contacts


def columns() -> list[str]:
    return META_COLUMNS + obs_names() + ACTION_COLUMNS + EXECUTED_COLUMNS + CONTACT_COLUMNS


def write_dataset(path: Path, table: pd.DataFrame, sidecar: dict) -> None:
    """Write the parquet and its sidecar, each atomically (temporary file, then rename)."""
    if list(table.columns) != columns():
        raise ValueError("reference table columns are not in the dataset layout")
    sidecar = {**sidecar, "layout_version": LAYOUT_VERSION, "columns": columns()}
    atomic_write(path, lambda p: table.to_parquet(p, index=False))
    write_json(path.with_suffix(".json"), sidecar)


def load_dataset(path: str | Path, robot_digest: str) -> tuple[np.ndarray, np.ndarray, dict]:
    """(observations (T, 109), labels a* (T, 12), sidecar), checked against the environment.
    The sidecar gets ``episode_keys`` (T,): one integer per (env, episode), so that a held-out
    split can keep whole episodes apart, ``since_start`` (T,) (:func:`steps_since_start`) and
    ``since_touchdown`` (T,) (:func:`steps_since_touchdown`).

    The arrays are read-only: ``gcpo train`` checks its dataset before Hydra starts the job and
    then trains on it, and that second load of unchanged files (same size and modification time)
    returns the first's arrays instead of reading and checking the parquet again."""
    path = Path(path)
    if not path.is_file():
        raise GcpoError(
            f"reference dataset '{path}' does not exist; make one with `gcpo gen-reference`"
        )
    meta_path = path.with_suffix(".json")
    if not meta_path.is_file():
        raise GcpoError(f"reference dataset '{path}' has no sidecar '{meta_path.name}'")
    stamps = tuple((f.stat().st_size, f.stat().st_mtime_ns) for f in (path, meta_path))
    obs, actions, meta = _read(path, path.resolve(), robot_digest, stamps)
    return obs, actions, dict(meta)


@functools.lru_cache(maxsize=1)
def _read(
    path: Path, resolved: Path, robot_digest: str, stamps: tuple
) -> tuple[np.ndarray, np.ndarray, dict]:
    """The load and its checks, cached by the files' identity (``resolved``, ``stamps``);
    ``path`` as the user gave it names the dataset in errors."""
    meta_path = path.with_suffix(".json")
    try:
        meta = json.loads(meta_path.read_text())
        table = pd.read_parquet(path)
    except Exception as exc:  # a truncated parquet, a sidecar that is not JSON
        raise GcpoError(f"reference dataset '{path}' cannot be read ({first_line(exc)})") from None
    expected = columns()
    if list(table.columns) != expected:
        missing = [c for c in expected if c not in table.columns]
        extra = [c for c in table.columns if c not in expected]
        detail = f"missing {missing[:3]}" if missing else f"unexpected {extra[:3]}"
        if not missing and not extra:
            detail = "columns in another order"
        raise GcpoError(
            f"reference dataset '{path}' does not match the environment's "
            f"observation/action layout ({detail}); regenerate it with "
            "`gcpo gen-reference`"
        )
    if meta.get("robot_digest") != robot_digest:
        raise GcpoError(
            f"reference dataset '{path}' was made for robot "
            f"{meta.get('robot_digest')}, the environment's robot is {robot_digest}"
        )
    _check_time(path, table)
    # row-major: the parquet's columns come out column-major, and a minibatch of rows gathered
    # from that took 5.8 ms for 4,096 pairs of the 960 k of a walk run, 0.15 ms from this
    obs = np.ascontiguousarray(table[obs_names()].to_numpy(dtype=np.float32))
    actions = np.ascontiguousarray(table[ACTION_COLUMNS].to_numpy(dtype=np.float32))
    if not (np.isfinite(obs).all() and np.isfinite(actions).all()):
        raise GcpoError(f"reference dataset '{path}' contains NaN or Inf values")
    keys = table["env"].to_numpy(np.int64) * 1_000_000 + table["episode"].to_numpy(np.int64)
    meta["episode_keys"] = keys
    meta["since_start"] = steps_since_start(table, keys)
    meta["since_touchdown"] = steps_since_touchdown(table, keys)
    for array in (obs, actions, meta["episode_keys"], meta["since_start"], meta["since_touchdown"]):
        array.setflags(write=False)  # shared by every caller of the cached load
    return obs, actions, meta


def steps_since_start(table: pd.DataFrame, keys: np.ndarray) -> np.ndarray:
    """(T,) control steps since the robot was last told to move after standing (a zero command,
    or the episode's start, followed by a nonzero one); a large number where it was not."""
    command = table[["command_forward", "command_lateral", "command_yaw_rate"]].to_numpy()
    moving = np.abs(command).max(axis=1) > 0
    out = np.full(len(table), 10**9, dtype=np.int64)
    for key in np.unique(keys):  # rows of one episode are consecutive steps, in order
        rows = np.flatnonzero(keys == key)
        onset = moving[rows] & ~np.concatenate([[False], moving[rows][:-1]])
        last = -(10**9)
        for i, r in enumerate(rows):
            if onset[i]:
                last = i
            if moving[r]:
                out[r] = i - last
    return out


def steps_since_touchdown(table: pd.DataFrame, keys: np.ndarray) -> np.ndarray:
    """(T,) control steps since a foot last touched down (0: this pair's step landed one, a
    foot in the air before it on the ground after it); a large number before any in its
    episode. A clone breaks κ q̈ most in the first 30 ms of stance (BENCHMARKS.md "Learning",
    third session of 2026-12-24); ``algo.guided.touchdown_weight`` draws these pairs more."""
    down = table[CONTACT_COLUMNS].to_numpy(dtype=bool)
    out = np.full(len(table), 10**9, dtype=np.int64)
    for key in np.unique(keys):  # rows of one episode are consecutive steps, in order
        rows = np.flatnonzero(keys == key)
        landed = np.concatenate([[False], (down[rows][1:] & ~down[rows][:-1]).any(axis=1)])
        hits = np.flatnonzero(landed)
        last = np.searchsorted(hits, np.arange(len(rows)), side="right") - 1  # latest hit <= i
        seen = last >= 0
        out[rows[seen]] = np.arange(len(rows))[seen] - hits[last[seen]]
    return out


def _check_time(path: Path, table: pd.DataFrame) -> None:
    """Within each environment's episode, time runs forward: the pairs are consecutive steps."""
    order = table[["env", "episode", "time_s"]].to_numpy(dtype=float)
    same = (order[1:, 0] == order[:-1, 0]) & (order[1:, 1] == order[:-1, 1])
    back = np.flatnonzero(same & ~(order[1:, 2] > order[:-1, 2]))
    if len(back):
        r = int(back[0]) + 1
        raise GcpoError(
            f"reference dataset '{path}': row {r + 1}, column 'time_s': time does not increase "
            f"within env {int(order[r, 0])} episode {int(order[r, 1])} "
            f"({order[r - 1, 2]:.6g} then {order[r, 2]:.6g})"
        )
