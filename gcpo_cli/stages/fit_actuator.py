"""``gcpo fit-actuator``: drive data (collected or a user's logs) -> the actuator network.

A user's logs may hold any subset of the joints; the one network is fitted to all of them and
the joints the data came from are named in ``summary.json`` and the sidecar. The network is
compared with the ideal PD model on the same held-out time blocks; both RMSEs go
to ``summary.json`` and the sidecar. Outputs: ``data/actuator/<name>.parquet`` (collected data,
in the documented log format), ``<name>.pt`` (weights, normaliser and architecture, for
``torch.load(weights_only=True)``), ``<name>.torchscript.pt`` and ``<name>.json``; in the run
directory ``summary.json``, ``validation.parquet`` (the held-out rows: measured, network and
ideal-PD torque, for ``gcpo plot actuator``) and ``torque_fit.png``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from omegaconf import DictConfig
from rich.console import Console
from rich.table import Table

from gcpo_cli.actuator.fit import (
    Samples,
    TrainParams,
    blocked_samples,
    fit,
    predict,
    rmse,
    split_blocks,
)
from gcpo_cli.actuator.logs import DriveSeries, read_logs, segment_series, write_log
from gcpo_cli.actuator.network import HISTORY, save
from gcpo_cli.control.trot import TrotParams
from gcpo_cli.env.factory import env_config
from gcpo_cli.errors import GcpoError, require
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import from_group
from gcpo_cli.plot.actuator import VALIDATION, torque_fit, validation_frame
from gcpo_cli.plot.figure import save as save_figure
from gcpo_cli.robot import JOINT_NAMES
from gcpo_cli.runs import (
    atomic_write,
    data_name,
    run_dir,
    save_config,
    seed_everything,
    write_json,
)
from gcpo_cli.stages.drive_data import CollectParams, collect


def _collect_params(cfg: DictConfig) -> CollectParams:
    c = dict(cfg.fit_actuator.collect)
    c["chirp_hz"], c["piece_s"] = tuple(c["chirp_hz"]), tuple(c["piece_s"])
    return from_group(CollectParams, c, "fit_actuator.collect")


def log_paths(logs) -> list[str] | None:
    """``fit_actuator.logs``: null (collect), one path or a non-empty list of paths."""
    if logs is None:
        return None
    paths = [logs] if isinstance(logs, str) else list(logs)
    if not paths or not all(isinstance(p, str) and p for p in paths):
        raise GcpoError(
            f"fit_actuator.logs: {paths!r}, expected a drive log's path or a non-empty list of "
            "them ([a.csv,b.parquet]), or null to collect data"
        )
    return paths


def _rows(series: list[DriveSeries], cfg: DictConfig, dt: float) -> tuple[Samples, float]:
    f = cfg.fit_actuator
    spacing = int(f.network.spacing)
    return blocked_samples(series, spacing, float(f.split.block_s), int(f.split.min_blocks), dt)


def validate(cfg: DictConfig) -> None:
    f = cfg.fit_actuator
    env = env_config(resolved(cfg))
    require(
        str(f.name).replace("_", "").replace("-", "").isalnum(),
        "fit_actuator.name",
        f.name,
        "letters, digits, '-' and '_' (it names the files)",
    )
    if f.logs is None:
        require(
            env.actuator["type"] in ("sea", "pd"),
            "actuator",
            env.actuator["type"],
            "an analytic drive to collect data with: 'sea' (default) or 'pd'",
        )
        c = _collect_params(cfg)
        require(c.num_envs >= 1, "fit_actuator.collect.num_envs", c.num_envs, "an integer >= 1")
        durations = [c.hang_s, c.stand_s, c.trot_s]
        require(
            min(durations) >= 0 and sum(durations) > 0,
            "fit_actuator.collect.hang_s/stand_s/trot_s",
            durations,
            "durations >= 0 s, not all zero",
        )
        TrotParams.from_config(cfg.controller)
    hidden = list(f.network.hidden)
    require(
        len(hidden) >= 1 and all(isinstance(h, int) and h >= 1 for h in hidden),
        "fit_actuator.network.hidden",
        hidden,
        "a list of layer widths >= 1",
    )
    require(
        isinstance(f.network.spacing, int) and f.network.spacing >= 1,
        "fit_actuator.network.spacing",
        f.network.spacing,
        "an integer >= 1 (control steps)",
    )
    t = from_group(TrainParams, f.train, "fit_actuator.train")
    require(t.epochs >= 1, "fit_actuator.train.epochs", t.epochs, "an integer >= 1")
    require(t.batch_size >= 1, "fit_actuator.train.batch_size", t.batch_size, "an integer >= 1")
    require(t.min_batches >= 1, "fit_actuator.train.min_batches", t.min_batches, "an integer >= 1")
    require(t.lr > 0, "fit_actuator.train.lr", t.lr, "> 0")
    require(t.patience >= 1, "fit_actuator.train.patience", t.patience, "an integer >= 1")
    require(
        0 < f.split.val_fraction < 1,
        "fit_actuator.split.val_fraction",
        f.split.val_fraction,
        "a fraction in (0, 1)",
    )
    require(f.split.block_s > 0, "fit_actuator.split.block_s", f.split.block_s, "> 0 s")
    require(
        isinstance(f.split.min_blocks, int) and f.split.min_blocks >= 2,
        "fit_actuator.split.min_blocks",
        f.split.min_blocks,
        "an integer >= 2",
    )
    paths = log_paths(f.logs)
    if paths is not None:  # every check of the data before anything is written
        _rows(read_logs(paths, env.control_dt, f.log_rate_hz), cfg, env.control_dt)


def run(cfg: DictConfig) -> None:
    seed_everything(cfg.seed)
    f = cfg.fit_actuator
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    dt = env_cfg.control_dt
    tty = sys.stderr.isatty()
    data_dir = Path("data") / "actuator"
    name = data_name(cfg, f.name, "anydrive")
    start = time.perf_counter()
    paths = log_paths(f.logs)
    if paths is None:
        trot = TrotParams.from_config(cfg.controller)
        segments = collect(env_cfg, _collect_params(cfg), int(cfg.seed), trot, tty)
        series = segment_series(segments, dt)
        sources = [str(data_dir / f"{name}.parquet")]
    else:
        series = read_logs(paths, dt, f.log_rate_hz)
        sources = paths
    collect_s = time.perf_counter() - start

    spacing = int(f.network.spacing)
    rows, block_s = _rows(series, cfg, dt)
    val = split_blocks(rows.block, float(f.split.val_fraction), int(cfg.seed))
    joints = [JOINT_NAMES[k] for k in np.unique(rows.joint)]
    start = time.perf_counter()
    result = fit(
        list(f.network.hidden),
        rows.x[~val],
        rows.y[~val],
        rows.x[val],
        rows.y[val],
        from_group(TrainParams, f.train, "fit_actuator.train"),
        int(cfg.seed),
        tty,
    )
    fit_s = time.perf_counter() - start
    b = f.baseline
    ideal = np.clip(
        b.kp * (rows.desired_position - rows.position) - b.kd * rows.velocity,
        -b.torque_limit,
        b.torque_limit,
    )
    net_pred = predict(result.net, rows.x)
    scores = {
        "network": {
            "val": rmse(net_pred[val], rows.y[val]),
            "train": rmse(net_pred[~val], rows.y[~val]),
        },
        "ideal_pd": {
            "val": rmse(ideal[val], rows.y[val]),
            "train": rmse(ideal[~val], rows.y[~val]),
        },
    }

    out = run_dir()
    if paths is None:
        write_log(data_dir / f"{name}.parquet", segments, dt)
    info = {
        "stage": "fit-actuator",
        "seed": cfg.seed,
        "data": sources,
        "joints": joints,
        "control_dt": dt,
        "segments": len(np.unique(rows.source)),
        "samples": {"train": int((~val).sum()), "val": int(val.sum())},
        "split": {
            "block_s": block_s,
            "blocks": {
                "train": len(np.unique(rows.block[~val])),
                "val": len(np.unique(rows.block[val])),
            },
            "gap_steps": (HISTORY - 1) * spacing,
        },
        "rmse_nm": scores,
        "ratio_network_to_ideal_pd": scores["network"]["val"] / scores["ideal_pd"]["val"],
        "epochs_run": len(result.val_rmse),
        "best_epoch": result.best_epoch,
        "val_rmse_curve": result.val_rmse,
        "train_rmse_curve": result.train_rmse,
        "baseline": dict(b),
        "network": {"hidden": list(f.network.hidden), "spacing": spacing},
    }
    if len(joints) > 1:
        info["val_rmse_per_joint_nm"] = _per_joint(rows, val, net_pred, ideal)
    weights = data_dir / f"{name}.pt"
    meta = {"seed": int(cfg.seed), "data": sources, "joints": joints, "kp": float(b.kp)}
    ts_path = save(result.net, weights, spacing, meta)
    write_json(weights.with_suffix(".json"), {**info, "config": plain, "run_dir": str(out)})
    held_out = validation_frame(
        rows.joint[val], rows.block[val], rows.step[val], rows.y[val], net_pred[val], ideal[val]
    )
    atomic_write(out / VALIDATION, lambda p: held_out.to_parquet(p, index=False))
    fig, numbers = torque_fit(held_out, dt)
    save_figure(fig, out, "torque_fit", "png", {"kind": "actuator", "run": str(out), **numbers})
    save_config(cfg, out)
    write_json(
        out / "summary.json",
        {
            **info,
            "weights": str(weights),
            "torchscript": str(ts_path),
            "collect_s": collect_s,
            "fit_s": fit_s,
        },
    )
    Console().print(_table(scores, joints))
    Console().print(f"wrote {weights}, {ts_path} and {out / 'summary.json'}")


def _per_joint(
    rows: Samples, val: np.ndarray, net_pred: np.ndarray, ideal: np.ndarray
) -> dict[str, dict]:
    """Validation RMSE of both models and the held-out sample count, per joint in the data."""
    out = {}
    for k in np.unique(rows.joint):
        sel = val & (rows.joint == k)
        held = sel.any()  # a joint logged only outside the held-out blocks has no figures
        out[JOINT_NAMES[k]] = {
            "network": rmse(net_pred[sel], rows.y[sel]) if held else None,
            "ideal_pd": rmse(ideal[sel], rows.y[sel]) if held else None,
            "samples": int(sel.sum()),
        }
    return out


def _table(scores: dict, joints: list[str]) -> Table:
    which = "all 12 joints" if len(joints) == 12 else ", ".join(joints)
    table = Table(title=f"torque RMSE on held-out time blocks (Nm), {which}")
    for col in ("model", "validation", "training"):
        table.add_column(col)
    for name, s in scores.items():
        table.add_row(name, f"{s['val']:.3f}", f"{s['train']:.3f}")
    return table
