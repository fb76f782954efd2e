"""``gcpo rollout``: run a fixed controller in the environment and report what it measured."""

from __future__ import annotations

import sys
import time

import numpy as np
import pandas as pd
from omegaconf import DictConfig
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from gcpo_cli.control.fixed import ReplayController, StandController, load_targets
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES
from gcpo_cli.env.violations import kappa_rates
from gcpo_cli.errors import require
from gcpo_cli.hydra_app import require_batch, resolved
from gcpo_cli.runs import atomic_write, run_dir, save_config, seed_everything, write_json

CONTROLLERS = ("stand", "replay")


def validate(cfg: DictConfig) -> None:
    env_config(resolved(cfg))
    r = cfg.rollout
    require(
        r.controller in CONTROLLERS,
        "rollout.controller",
        r.controller,
        f"one of {list(CONTROLLERS)}",
    )
    require(
        isinstance(r.duration_s, int | float) and r.duration_s > 0,
        "rollout.duration_s",
        r.duration_s,
        "a duration > 0 s",
    )
    require_batch(r, "rollout")
    require(r.integral_gain >= 0, "rollout.integral_gain", r.integral_gain, ">= 0 1/s")
    if r.controller == "replay":
        require(
            r.targets_file is not None,
            "rollout.targets_file",
            None,
            "a parquet/CSV file of joint targets when rollout.controller=replay",
        )
        load_targets(r.targets_file)


def run(cfg: DictConfig) -> None:
    seed_everything(cfg.seed)
    out = run_dir()
    r = cfg.rollout
    env_cfg = env_config(resolved(cfg))
    steps = int(round(r.duration_s / env_cfg.control_dt))
    env = make_vector_env(r.num_envs, env_cfg, workers=r.workers)
    if r.controller == "stand":
        controller = StandController(
            env_cfg.robot.nominal_q, r.num_envs, env_cfg.control_dt, r.integral_gain
        )
    else:
        controller = ReplayController(r.targets_file, r.num_envs)
    obs, _ = env.reset(seed=int(cfg.seed))
    records, ends = [], []
    start = time.perf_counter()
    with Progress(disable=not sys.stderr.isatty(), transient=True) as progress:
        bar = progress.add_task(f"rollout ({r.num_envs} envs)", total=steps)
        for t in range(steps):
            obs, reward, terminated, truncated, info = env.step(controller.act(obs))
            done = terminated | truncated
            if done.any():
                controller.reset(np.flatnonzero(done))
                ends += [
                    (t, i, info["termination_cause"][i] or "time_limit")
                    for i in np.flatnonzero(done)
                ]
            base = info.get("final_obs", obs)
            records.append(_record(t, base, reward, info, env_cfg.control_dt))
            progress.advance(bar)
    wall = time.perf_counter() - start
    env.close()
    trace = pd.DataFrame({k: np.concatenate([r[k] for r in records]) for k in records[0]})
    summary = _summarise(trace, ends, wall, steps, cfg)
    save_config(cfg, out)
    if r.save_trace:
        atomic_write(out / "trace.parquet", lambda p: trace.to_parquet(p, index=False))
    write_json(out / "summary.json", summary)
    Console().print(_table(summary))
    Console().print(f"wrote {out / 'summary.json'}")


def _record(t: int, obs: np.ndarray, reward: np.ndarray, info: dict, dt: float) -> dict:
    """One step of the trace, as columns (joined into one table at the end)."""
    n = len(reward)
    frame = {
        "step": np.full(n, t),
        "time_s": np.full(n, (t + 1) * dt),
        "env": np.arange(n),
        "base_height": obs[:, 0],
        "roll": obs[:, 1],
        "pitch": obs[:, 2],
        "v_forward": obs[:, 4],
        "v_lateral": obs[:, 5],
        "yaw_rate": obs[:, 9],
        "reward": reward,
    }
    for k, name in enumerate(KAPPA_NAMES):
        frame[f"cost_{name}"] = info["costs"][:, k]
    for k, name in enumerate(ETA_NAMES):
        frame[f"eta_{name}"] = info["eta"][:, k]
    return frame


def _summarise(trace: pd.DataFrame, ends: list, wall: float, steps: int, cfg: DictConfig) -> dict:
    causes: dict[str, int] = {}
    for _, _, cause in ends:
        for c in cause.split(","):
            causes[c] = causes.get(c, 0) + 1
    falls = sum(1 for _, _, c in ends if c != "time_limit")
    n_env_steps = steps * cfg.rollout.num_envs
    return {
        "stage": "rollout",
        "seed": cfg.seed,
        "controller": cfg.rollout.controller,
        "num_envs": cfg.rollout.num_envs,
        "steps_per_env": steps,
        "env_steps": n_env_steps,
        "wall_time_s": wall,
        "env_steps_per_s": n_env_steps / wall,
        "episodes_ended": len(ends),
        "terminations": falls,
        "end_causes": causes,
        "base_height_mean_m": float(trace.base_height.mean()),
        "base_height_min_m": float(trace.base_height.min()),
        "abs_roll_pitch_max_rad": float(np.abs(trace[["roll", "pitch"]]).to_numpy().max()),
        "reward_mean": float(trace.reward.mean()),
        "kappa_violation_rate": kappa_rates(trace[[f"cost_{n}" for n in KAPPA_NAMES]].to_numpy()),
    }


def _table(summary: dict) -> Table:
    table = Table(
        title=f"rollout: {summary['controller']} controller, "
        f"{summary['num_envs']} envs x {summary['steps_per_env']} steps"
    )
    table.add_column("measure")
    table.add_column("value", justify="right")
    for key in (
        "env_steps_per_s",
        "terminations",
        "base_height_mean_m",
        "base_height_min_m",
        "abs_roll_pitch_max_rad",
        "reward_mean",
    ):
        table.add_row(key, f"{summary[key]:.4g}")
    for name, rate in summary["kappa_violation_rate"].items():
        table.add_row(f"kappa {name} violated [% of steps]", f"{100 * rate:.3g}")
    return table
