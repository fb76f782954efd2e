"""``gcpo gen-reference``: the trot controller's reference state-action pairs (paper Alg. 1, D).

Every environment runs the command schedule ``in_user`` segment by segment; at every control
step the stage records the observation the policy would see and the controller's action a*.
With ``gen_reference.action_noise.std`` > 0 the controller acts through Gaussian noise on its
joint targets while its clean action stays the label (DART, Laskey et al. 2017): the data then
holds the states a clone's own small errors lead to, with the teacher's correction as the label.
Cloned from clean data, a policy that matched the trot to an MSE of 1e-5 rad² did not walk (it
never saw a state off the trot's own path); from σ = 0.05 rad data it did (issue "A policy that
walks", item 4). With ``gen_reference.delay_ms`` > 0 the executed targets also reach the
drives late, as in the paper's delay experiment, so that D holds the states delays lead to (a
clone of nominal data fell under delays its teacher rode out); with
``gen_reference.weak_drives.share`` > 0 one drive per environment is weakened in that share of
them, as in the paper's weak-actuator test (``gcpo_cli/reference/perturbations.py``). The
executed targets are recorded too (``executed_<joint>``).
Falls (eta terminations) are cut from the dataset with the ``fall_cut_s`` before them and
counted, with the eta terms that raised them (``falls_by_cause``: under DART noise, which of the
no-go limits the teacher breaks); the statistics per segment go to ``summary.json``, the sidecar
and a printed table.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.commands import Segment, parse_schedule
from gcpo_cli.env.delay import DelayLine
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.layout import obs_names, obs_slices
from gcpo_cli.env.randomize import draw_command
from gcpo_cli.env.settings import ETA_NAMES, EnvConfig
from gcpo_cli.env.violations import kappa_rates
from gcpo_cli.errors import require
from gcpo_cli.hydra_app import require_batch, resolved
from gcpo_cli.hydra_configs import from_group
from gcpo_cli.reference.dataset import (
    ACTION_COLUMNS,
    CONTACT_COLUMNS,
    EXECUTED_COLUMNS,
    columns,
    write_dataset,
)
from gcpo_cli.reference.perturbations import (
    ActionNoise,
    NoiseInjector,
    WeakDrives,
    delays,
)
from gcpo_cli.runs import data_name, run_dir, save_config, seed_everything, write_json

_CMD = obs_slices()["command"]
_Q = obs_slices()["joint_position"]


def _action_noise(cfg: DictConfig) -> ActionNoise:
    return from_group(ActionNoise, cfg.gen_reference.action_noise, "gen_reference.action_noise")


def _weak_drives(cfg: DictConfig) -> WeakDrives:
    return from_group(WeakDrives, cfg.gen_reference.weak_drives, "gen_reference.weak_drives")


def schedule(cfg: DictConfig, env: EnvConfig, rng: np.random.Generator) -> list[Segment]:
    """The configured segments, then ``random_segments`` drawn as training draws its commands
    (the task's ranges; with ``task.command_axes=one`` one axis at a time)."""
    g = cfg.gen_reference
    dt = env.control_dt
    out = parse_schedule(g.schedule, "gen_reference.schedule", dt, g.restart_each_segment)
    if out:  # every environment starts from a fresh stance
        out[0] = dataclasses.replace(out[0], restart=True)
    for _ in range(g.random_segments):
        steps = int(round(g.random_duration_s / dt))
        out.append(Segment(draw_command(env, rng), steps, bool(g.restart_each_segment)))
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
    require(g.delay_ms >= 0, "gen_reference.delay_ms", g.delay_ms, "a delay >= 0 ms (0: off)")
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
    schedule(cfg, env, np.random.default_rng(0))
    TrotParams.from_config(cfg.controller)
    _action_noise(cfg)
    _weak_drives(cfg)


def run(cfg: DictConfig) -> None:
    seed_everything(cfg.seed)
    g = cfg.gen_reference
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    dt = env_cfg.control_dt
    segments = schedule(cfg, env_cfg, np.random.default_rng(cfg.seed))
    # episodes never hit the time limit inside the schedule, whose commands are not resampled
    steps = sum(s.steps for s in segments) + 1
    plain["task"]["max_episode_steps"], plain["task"]["resample_s"] = steps, None  # the sidecar's
    env_cfg = dataclasses.replace(env_cfg, max_episode_steps=steps, resample_steps=None)
    n = g.num_envs
    weak = _weak_drives(cfg)
    scales = weak.gain_scales(n, int(cfg.seed), env_cfg.actuator.get("position_gain_scale"))
    if scales is not None:  # one row per environment; the teacher keeps the nominal gain
        actuator = {**env_cfg.actuator, "position_gain_scale": scales.tolist()}
        env_cfg = dataclasses.replace(env_cfg, actuator=actuator)
    env = make_vector_env(n, env_cfg, workers=g.workers)
    trot = TrotController.for_env(env_cfg, n, TrotParams.from_config(cfg.controller))
    noise = NoiseInjector(_action_noise(cfg), n, int(cfg.seed))
    delay = DelayLine(delays(g.delay_ms, n), dt, np.random.default_rng([int(cfg.seed), 0xDE1A]))
    log = _Log(n)
    start = time.perf_counter()
    obs = None
    with Progress(disable=not sys.stderr.isatty(), transient=True) as progress:
        bar = progress.add_task("gen-reference", total=sum(s.steps for s in segments))
        for k, seg in enumerate(segments):
            command = np.tile(seg.command, (n, 1))
            if obs is None or seg.restart:
                seed = int(cfg.seed) if obs is None else None
                obs, _ = env.reset(seed=seed, options={"command": command})
                trot.reset(np.arange(n))
                delay.reset(np.arange(n), obs[:, _Q])
                log.new_episodes(np.arange(n), getattr(env, "draws", None))
            else:
                env.set_command(command)
                obs[:, _CMD] = command
            for t in range(seg.steps):
                action = trot.act(obs)
                executed, _ = delay(noise(action))
                next_obs, _, terminated, truncated, info = env.step(executed)
                log.add(
                    k,
                    t,
                    obs,
                    action,
                    executed,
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
                    delay.reset(ids, next_obs[ids][:, _Q])
                    env.set_command(command)
                    next_obs[ids, _CMD] = seg.command
                    log.new_episodes(ids, getattr(env, "draws", None))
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
        "action_noise": OmegaConf.to_container(g.action_noise, resolve=True),
        "delay_ms": [float(d) for d in delays(g.delay_ms, n)],  # each environment's largest
        "weak_drive": weak.drives(n, int(cfg.seed)),  # each environment's (None: nominal)
        "segments": stats,
        "rows": len(table),
        "falls": int(fell.sum()),
        "fallen_robots": log.fallen_robots(),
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
    Console().print(_table(stats, n, float(g.settle_s)))
    if sidecar["fallen_robots"] and env_cfg.randomization.torque_scale is not None:
        scales = ", ".join(f"{r['torque_scale']:.2f}" for r in sidecar["fallen_robots"])
        Console().print(f"fallen robots' torque scales s_t: {scales} (summary.json: fallen_robots)")
    Console().print(f"wrote {path} ({len(table)} state-action pairs) and {out / 'summary.json'}")


class _Log:
    """Per-step arrays of what was observed, done and measured, for all environments."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.episode = np.full(n, -1)
        self.since_spawn = np.zeros(n, dtype=int)
        self._next_episode = 0
        self.rows: list[dict] = []
        self.draw_of: dict[int, dict[str, float]] = {}  # episode -> its robot's draw

    def new_episodes(self, ids: np.ndarray, draws: list | None = None) -> None:
        """Fresh episodes in environments ``ids``, with the env's ``draws`` after their reset
        (None where worker processes hold them). Read from ``env.draws`` at a fall, the draw
        would already be the next robot's: the environment resets itself."""
        for i in ids:
            self.episode[i] = self._next_episode
            if draws is not None:
                self.draw_of[self._next_episode] = draws[i].scalars()
            self._next_episode += 1
        self.since_spawn[ids] = 0

    def fallen_robots(self) -> list[dict] | None:
        """Each fall's segment, environment and robot (EpisodeDraw.scalars), in step order;
        None where the draws were not known."""
        if not self.draw_of:
            return None
        fell, episode = self.stacked("fell"), self.stacked("episode")
        return [
            {"segment": self.rows[t]["segment"], "env": int(i), **self.draw_of[episode[t, i]]}
            for t, i in zip(*np.nonzero(fell), strict=True)
        ]

    def add(self, segment: int, t: int, obs, action, executed, after, info, terminated) -> None:
        self.rows.append(
            {
                "segment": segment,
                "t": t,
                "episode": self.episode.copy(),
                "obs": obs.copy(),
                "action": np.asarray(action, dtype=float).copy(),
                "executed": np.asarray(executed, dtype=float).copy(),
                "measured": after[:, [4, 5, 9]],  # forward, lateral velocity, yaw rate
                "torque": np.abs(info["torque"]).sum(axis=1),
                "feet": info["contacts"].astype(bool),  # each foot down after the step
                "costs": info["costs"].copy(),
                "fell": terminated.copy(),
                "causes": info["eta"] & terminated[:, None],  # the eta terms that ended it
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
        executed = self.stacked("executed")[t_idx, env_idx]
        feet = self.stacked("feet")[t_idx, env_idx]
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
                pd.DataFrame(executed, columns=EXECUTED_COLUMNS),
                pd.DataFrame(feet, columns=CONTACT_COLUMNS),
            ],
            axis=1,
        )
        return table[columns()], fell


def _segment_stats(
    log: _Log, segments: list[Segment], settle: int, fell: np.ndarray, dt: float, spawn: int
) -> list[dict]:
    """Tracking errors (all steps, and after ``settle``), falls, contacts, torque, costs.

    Foot contacts and κ violations (:mod:`gcpo_cli.env.violations`, as every stage counts them)
    are counted from ``spawn`` steps into each episode on (the eta grace period, while the robot
    drops onto the ground from its spawn state)."""
    reached = log.stacked("measured")  # the velocity reached by each step
    seg_of = np.array([r["segment"] for r in log.rows])
    t_of = np.array([r["t"] for r in log.rows])
    torque, contacts = log.stacked("torque"), log.stacked("feet").sum(axis=2)
    costs = log.stacked("costs")
    causes = log.stacked("causes")
    since_spawn = log.stacked("since_spawn")
    out = []
    for k, seg in enumerate(segments):
        rows = seg_of == k
        settled = rows & (t_of >= settle)
        counted = since_spawn[rows] >= spawn
        walking = contacts[rows][counted]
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
                # per eta term (ETA_NAMES), the terminations it took part in (one can raise several)
                "falls_by_cause": dict(
                    zip(ETA_NAMES, causes[rows].sum(axis=(0, 1)).tolist(), strict=True)
                ),
                "min_contacts": int(walking.min()) if walking.size else None,
                "steps_below_two_contacts": float((walking < 2).mean()) if walking.size else None,
                "summed_abs_torque_mean_nm": float(torque[rows].mean()),
                "kappa_violation_rate": kappa_rates(costs[rows], counted),
            }
        )
    return out


def _table(stats: list[dict], n: int, settle_s: float) -> Table:
    """The per-segment figures a reader checks a controller by, narrow enough for 80 columns."""
    table = Table(
        title=f"trot controller, {n} environments per segment",
        caption=f"RMS after the first {settle_s:g} s of each segment; feet: steps with >= 2 "
        "feet down; κ q̈: steps over the κ joint-acceleration limit",
    )
    for col in ("command", "falls", "RMS fwd", "RMS lat", "RMS yaw", "feet %", "κ q̈ %", "Σ|τ|"):
        table.add_column(col, justify="right")
    for s in stats:
        below = s["steps_below_two_contacts"]
        table.add_row(
            " ".join(f"{c:g}" for c in s["command"]),
            str(s["falls"]),
            f"{s['rms_forward_settled']:.3f}",
            f"{s['rms_lateral_settled']:.3f}",
            f"{s['rms_yaw_rate_settled']:.3f}",
            "-" if below is None else f"{100 * (1 - below):.1f}",
            f"{100 * s['kappa_violation_rate']['joint_acceleration']:.1f}",
            f"{s['summed_abs_torque_mean_nm']:.0f}",
        )
    return table
