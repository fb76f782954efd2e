"""``gcpo gen-reference``: the trot controller's reference state-action pairs (paper Alg. 1, D).

Every environment runs the command schedule ``in_user`` segment by segment; at every control
step the stage records the observation the policy would see and the controller's action a*.
Falls (eta terminations) are cut from the dataset with the ``fall_cut_s`` before them and
counted; the statistics per segment go to ``summary.json``, the sidecar and a printed table.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.config import KAPPA_NAMES
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.layout import obs_names, obs_slices
from gcpo_cli.errors import require
from gcpo_cli.reference.dataset import ACTION_COLUMNS, META_COLUMNS, write_dataset
from gcpo_cli.runs import data_name, run_dir, save_config, seed_everything, write_json
from gcpo_cli.stage import require_batch, resolved

_CMD = obs_slices()["command"]


@dataclass(frozen=True)
class Segment:
    command: np.ndarray  # (3,) forward, lateral, yaw rate
    steps: int


def schedule(cfg: DictConfig, dt: float, rng: np.random.Generator) -> list[Segment]:
    """The configured segments, then ``random_segments`` drawn from the task's command ranges."""
    g = cfg.gen_reference
    out = []
    for k, seg in enumerate(g.schedule):
        key = f"gen_reference.schedule[{k}]"
        require(
            len(seg.command) == 3,
            f"{key}.command",
            list(seg.command),
            "[forward, lateral, yaw_rate]",
        )
        require(seg.duration_s > 0, f"{key}.duration_s", seg.duration_s, "a duration > 0 s")
        out.append(Segment(np.asarray(seg.command, dtype=float), int(round(seg.duration_s / dt))))
    task = cfg.task.command
    low = np.array([task.forward[0], task.lateral[0], task.yaw_rate[0]])
    high = np.array([task.forward[1], task.lateral[1], task.yaw_rate[1]])
    for _ in range(g.random_segments):
        out.append(Segment(rng.uniform(low, high), int(round(g.random_duration_s / dt))))
    require(len(out) > 0, "gen_reference.schedule", [], "at least one segment")
    return out


def validate(cfg: DictConfig) -> None:
    env = env_config(resolved(cfg))
    g = cfg.gen_reference
    require_batch(g, "gen_reference")
    require(
        isinstance(g.random_segments, int) and g.random_segments >= 0,
        "gen_reference.random_segments",
        g.random_segments,
        "an integer >= 0",
    )
    require(
        g.settle_s >= 0 and g.fall_cut_s >= 0,
        "gen_reference.settle_s/fall_cut_s",
        [g.settle_s, g.fall_cut_s],
        "durations >= 0 s",
    )
    require(
        str(g.name).replace("_", "").replace("-", "").isalnum(),
        "gen_reference.name",
        g.name,
        "letters, digits, '-' and '_' (it names the file)",
    )
    schedule(cfg, env.control_dt, np.random.default_rng(0))
    TrotParams(**cfg.controller)


def run(cfg: DictConfig) -> None:
    seed_everything(cfg.seed)
    g = cfg.gen_reference
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    dt = env_cfg.control_dt
    segments = schedule(cfg, dt, np.random.default_rng(cfg.seed))
    # episodes never hit the time limit inside the schedule
    plain["task"]["max_episode_steps"] = sum(s.steps for s in segments) + 1
    n = g.num_envs
    env = make_vector_env(n, plain, workers=g.workers)
    trot = TrotController(env_cfg.robot, n, dt, env_cfg.kp, TrotParams(**cfg.controller))
    log = _Log(n)
    start = time.perf_counter()
    obs = None
    with Progress(disable=not sys.stderr.isatty(), transient=True) as progress:
        bar = progress.add_task("gen-reference", total=sum(s.steps for s in segments))
        for k, seg in enumerate(segments):
            command = np.tile(seg.command, (n, 1))
            if obs is None or g.restart_each_segment:
                seed = int(cfg.seed) if obs is None else None
                obs, _ = env.reset(seed=seed, options={"command": command})
                trot.reset(np.arange(n))
                log.new_episodes(np.arange(n))
            else:
                env.set_command(command)
                obs[:, _CMD] = command
            for t in range(seg.steps):
                action = trot.act(obs)
                next_obs, _, terminated, truncated, info = env.step(action)
                log.add(
                    k,
                    t,
                    obs,
                    action,
                    next_obs
                    if "final_obs" not in info
                    else np.where(info["_final_obs"][:, None], info["final_obs"], next_obs),
                    info,
                    terminated,
                )
                done = terminated | truncated
                if done.any():  # a fall: a fresh stance, same segment command
                    ids = np.flatnonzero(done)
                    trot.reset(ids)
                    env.set_command(command)
                    next_obs[ids, _CMD] = seg.command
                    log.new_episodes(ids)
                obs = next_obs
                progress.advance(bar)
    wall = time.perf_counter() - start
    env.close()

    table, fell = log.dataset(int(round(g.fall_cut_s / dt)), dt)
    stats = _segment_stats(
        log, segments, int(round(g.settle_s / dt)), fell, dt, env_cfg.constraints.eta_grace_steps
    )
    out = run_dir()
    path = Path("data") / "reference" / f"{data_name(cfg, g.name, 'trot')}.parquet"
    sidecar = {
        "stage": "gen-reference",
        "seed": cfg.seed,
        "robot_digest": env_cfg.robot.digest(),
        "control_dt": dt,
        "schedule": [{"command": s.command.tolist(), "duration_s": s.steps * dt} for s in segments],
        "segments": stats,
        "rows": len(table),
        "falls": int(fell.sum()),
        "config": plain,
        "run_dir": str(out),
    }
    write_dataset(path, table, sidecar)
    save_config(cfg, out)
    summary = {k: v for k, v in sidecar.items() if k != "config"}
    summary.update(
        dataset=str(path),
        wall_time_s=wall,
        env_steps_per_s=sum(s.steps for s in segments) * n / wall,
    )
    write_json(out / "summary.json", summary)
    Console().print(_table(stats, n))
    Console().print(f"wrote {path} ({len(table)} state-action pairs) and {out / 'summary.json'}")


class _Log:
    """Per-step arrays of what was observed, done and measured, for all environments."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.episode = np.full(n, -1)
        self.since_spawn = np.zeros(n, dtype=int)
        self._next_episode = 0
        self.rows: list[dict] = []

    def new_episodes(self, ids: np.ndarray) -> None:
        for i in ids:
            self.episode[i] = self._next_episode
            self._next_episode += 1
        self.since_spawn[ids] = 0

    def add(self, segment: int, t: int, obs, action, after, info, terminated) -> None:
        self.rows.append(
            {
                "segment": segment,
                "t": t,
                "episode": self.episode.copy(),
                "obs": obs.copy(),
                "action": np.asarray(action, dtype=float).copy(),
                "measured": after[:, [4, 5, 9]],  # forward, lateral velocity, yaw rate
                "torque": np.abs(info["torque"]).sum(axis=1),
                "contacts": info["contacts"].sum(axis=1),
                "violated": info["costs"] > 0,
                "fell": terminated.copy(),
                "since_spawn": self.since_spawn.copy(),
            }
        )
        self.since_spawn += 1

    def stacked(self, key: str) -> np.ndarray:
        return np.stack([r[key] for r in self.rows])  # (T, N, ...)

    def dataset(self, cut: int, dt: float) -> tuple[pd.DataFrame, np.ndarray]:
        """The kept (observation, a*) rows, and the fall flags (T, N)."""
        fell = self.stacked("fell")
        episode = self.stacked("episode")
        keep = np.ones_like(fell)
        for t, i in zip(*np.nonzero(fell), strict=True):
            same = episode[: t + 1, i] == episode[t, i]
            first = max(0, t - cut)
            keep[first : t + 1, i] &= ~same[first:]
        t_idx, env_idx = np.nonzero(keep)
        obs, action = self.stacked("obs")[t_idx, env_idx], self.stacked("action")[t_idx, env_idx]
        segment = np.array([r["segment"] for r in self.rows])[t_idx]
        step = np.array([r["t"] for r in self.rows])[t_idx]
        meta = pd.DataFrame(
            {
                "env": env_idx,
                "episode": episode[t_idx, env_idx],
                "step": step,
                "time_s": step * dt,
                "segment": segment,
            }
        )
        table = pd.concat(
            [
                meta,
                pd.DataFrame(obs, columns=obs_names()),
                pd.DataFrame(action, columns=ACTION_COLUMNS),
            ],
            axis=1,
        )
        order = META_COLUMNS + obs_names() + ACTION_COLUMNS
        return table[order], fell


def _segment_stats(
    log: _Log, segments: list[Segment], settle: int, fell: np.ndarray, dt: float, spawn: int
) -> list[dict]:
    """Tracking errors (all steps, and after ``settle``), falls, contacts, torque, costs.

    Foot contacts are counted from ``spawn`` steps into each episode on (the eta grace period,
    while the robot drops onto the ground from its spawn state)."""
    reached = log.stacked("measured")  # the velocity reached by each step
    seg_of = np.array([r["segment"] for r in log.rows])
    t_of = np.array([r["t"] for r in log.rows])
    torque, contacts = log.stacked("torque"), log.stacked("contacts")
    violated = log.stacked("violated")
    since_spawn = log.stacked("since_spawn")
    out = []
    for k, seg in enumerate(segments):
        rows = seg_of == k
        settled = rows & (t_of >= settle)
        walking = contacts[rows][since_spawn[rows] > spawn]
        measured = reached[rows]
        err = measured - seg.command
        err_settled = reached[settled] - seg.command
        rms = np.sqrt(np.mean(err**2, axis=(0, 1)))
        rms_settled = np.sqrt(np.mean(err_settled**2, axis=(0, 1))) if settled.any() else rms
        out.append(
            {
                "command": seg.command.tolist(),
                "duration_s": seg.steps * dt,
                "rms_forward": float(rms[0]),
                "rms_lateral": float(rms[1]),
                "rms_yaw_rate": float(rms[2]),
                "rms_forward_settled": float(rms_settled[0]),
                "rms_lateral_settled": float(rms_settled[1]),
                "rms_yaw_rate_settled": float(rms_settled[2]),
                "mean_measured": measured.reshape(-1, 3).mean(axis=0).tolist(),
                "falls": int(fell[rows].sum()),
                "min_contacts": int(walking.min()) if walking.size else None,
                "steps_below_two_contacts": float((walking < 2).mean()) if walking.size else None,
                "summed_abs_torque_mean_nm": float(torque[rows].mean()),
                "kappa_violation_rate": {
                    n: float(violated[rows][..., j].mean()) for j, n in enumerate(KAPPA_NAMES)
                },
            }
        )
    return out


def _table(stats: list[dict], n: int) -> Table:
    table = Table(title=f"trot controller, {n} environments per segment")
    for col in (
        "command",
        "falls",
        "RMS fwd",
        "RMS lat",
        "RMS yaw",
        "RMS fwd settled",
        "min feet",
        "sum|tau| Nm",
    ):
        table.add_column(col, justify="right")
    for s in stats:
        table.add_row(
            ", ".join(f"{c:.2f}" for c in s["command"]),
            str(s["falls"]),
            f"{s['rms_forward']:.3f}",
            f"{s['rms_lateral']:.3f}",
            f"{s['rms_yaw_rate']:.3f}",
            f"{s['rms_forward_settled']:.3f}",
            str(s["min_contacts"]),
            f"{s['summed_abs_torque_mean_nm']:.1f}",
        )
    return table
