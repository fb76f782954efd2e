"""``gcpo fit-actuator``: drive data (collected or a user's log) -> the actuator network.

The network is compared with the ideal PD model on the same held-out time blocks; both RMSEs go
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

from gcpo_cli.actuator.fit import TrainParams, fit, predict, rmse, samples, split_blocks
from gcpo_cli.actuator.logs import read_log, write_log
from gcpo_cli.actuator.network import save
from gcpo_cli.control.trot import TrotParams
from gcpo_cli.env.factory import env_config
from gcpo_cli.errors import require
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
    else:
        read_log(f.logs, env.control_dt, f.log_rate_hz)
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
    require(t.lr > 0, "fit_actuator.train.lr", t.lr, "> 0")
    require(t.patience >= 1, "fit_actuator.train.patience", t.patience, "an integer >= 1")
    require(
        0 < f.split.val_fraction < 1,
        "fit_actuator.split.val_fraction",
        f.split.val_fraction,
        "a fraction in (0, 1)",
    )
    require(f.split.block_s > 0, "fit_actuator.split.block_s", f.split.block_s, "> 0 s")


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
    if f.logs is None:
        trot = TrotParams.from_config(cfg.controller)
        segments = collect(env_cfg, _collect_params(cfg), int(cfg.seed), trot, tty)
        source = str(data_dir / f"{name}.parquet")
    else:
        segments = read_log(f.logs, dt, f.log_rate_hz)
        source = str(f.logs)
    collect_s = time.perf_counter() - start

    spacing = int(f.network.spacing)
    rows = samples(segments, spacing, max(1, int(round(f.split.block_s / dt))))
    val = split_blocks(rows.block, float(f.split.val_fraction), int(cfg.seed))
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
    per_joint = {
        j: {
            "network": rmse(net_pred[val & (rows.joint == k)], rows.y[val & (rows.joint == k)]),
            "ideal_pd": rmse(ideal[val & (rows.joint == k)], rows.y[val & (rows.joint == k)]),
        }
        for k, j in enumerate(JOINT_NAMES)
    }

    out = run_dir()
    if f.logs is None:
        write_log(data_dir / f"{name}.parquet", segments, dt)
    info = {
        "stage": "fit-actuator",
        "seed": cfg.seed,
        "data": source,
        "control_dt": dt,
        "segments": len(segments),
        "samples": {"train": int((~val).sum()), "val": int(val.sum())},
        "rmse_nm": scores,
        "val_rmse_per_joint_nm": per_joint,
        "ratio_network_to_ideal_pd": scores["network"]["val"] / scores["ideal_pd"]["val"],
        "epochs_run": len(result.val_rmse),
        "best_epoch": result.best_epoch,
        "val_rmse_curve": result.val_rmse,
        "train_rmse_curve": result.train_rmse,
        "baseline": dict(b),
        "network": {"hidden": list(f.network.hidden), "spacing": spacing},
    }
    weights = data_dir / f"{name}.pt"
    ts_path = save(
        result.net, weights, spacing, {"seed": int(cfg.seed), "data": source, "kp": float(b.kp)}
    )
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
    Console().print(_table(scores))
    Console().print(f"wrote {weights}, {ts_path} and {out / 'summary.json'}")


def _table(scores: dict) -> Table:
    table = Table(title="torque RMSE on held-out time blocks (Nm)")
    for col in ("model", "validation", "training"):
        table.add_column(col)
    for name, s in scores.items():
        table.add_row(name, f"{s['val']:.3f}", f"{s['train']:.3f}")
    return table
