"""``gcpo evaluate``: the paper's robustness experiments for a policy and for the trot controller.

For every agent (the checkpoint's policy, the trot controller, or both for ``scenario=all``) and
every scenario, the variants run as parallel seeded episodes; the stage writes, under
``<run>/<agent>/<scenario>/``: ``traces.parquet`` (per step), ``episodes.csv``,
``summary.csv`` (per variant and command segment), ``variants.csv`` (per variant) and
``summary.json``; with more than one scenario or agent also ``combined.csv``/``combined.md``,
the agents side by side with the paper's figures.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf
from rich.console import Console, Group
from rich.progress import Progress

from gcpo_cli.control.trot import TrotParams
from gcpo_cli.env.factory import env_config
from gcpo_cli.env.settings import KAPPA_NAMES, EnvConfig
from gcpo_cli.env.violations import kappa_limit_text
from gcpo_cli.errors import require
from gcpo_cli.evaluate import extras, metrics, summaries
from gcpo_cli.evaluate import scenario as sc
from gcpo_cli.evaluate.agents import (
    PolicyAgent,
    TrotAgent,
    checkpoint_path,
    policy_checkpoint,
    trained_network,
)
from gcpo_cli.evaluate.runner import run_batch
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import config_dir
from gcpo_cli.runs import atomic_write, run_dir, save_config, seed_everything, write_json

AGENTS = ("policy", "trot")


@dataclass(frozen=True)
class AgentJob:
    """What every scenario of one agent runs with."""

    agent: str  # one of AGENTS
    plain: dict  # the resolved config
    env_cfg: EnvConfig
    seed: int
    num_envs_max: int  # evaluate.*
    workers: int
    settle_s: float
    spawn_s: float
    torque_bin_mps: float
    payload: dict | None  # the policy's checkpoint (agent policy)
    trot_params: TrotParams | None  # (agent trot)
    advance: Callable[[int], None]  # the progress bar


def _agents(cfg: DictConfig) -> list[str]:
    kind = cfg.controller.name
    require(kind in AGENTS, "controller", kind, f"one of {list(AGENTS)}")
    compare = cfg.evaluate.compare_trot
    if compare is None:
        compare = set(cfg.scenarios) == set(_all_names())
    return ["policy", "trot"] if kind == "policy" and compare else [kind]


def _all_names() -> list[str]:
    return [str(d) for d in OmegaConf.load(config_dir() / "scenario" / "all.yaml").defaults]


def _trot_params(cfg: DictConfig) -> TrotParams:
    """The controller group when it is the agent; conf/controller/trot.yaml as the baseline."""
    group = cfg.controller if cfg.controller.name == "trot" else None
    if group is None:
        group = OmegaConf.load(config_dir() / "controller" / "trot.yaml")
    return TrotParams.from_config(group)


def _scenarios(cfg: DictConfig, env: EnvConfig) -> dict[str, sc.Scenario]:
    perturb = OmegaConf.to_container(cfg.perturb, resolve=True)
    ev = OmegaConf.to_container(cfg.evaluate, resolve=True)
    found = {
        name: sc.load(name, body, perturb, ev, env.control_dt, env.kp)
        for name, body in OmegaConf.to_container(cfg.scenarios, resolve=True).items()
    }
    for scenario in found.values():
        extras.check(scenario)
        summaries.check(scenario)
    return found


def validate(cfg: DictConfig) -> None:
    cfg = trained_network(cfg)
    env = env_config(resolved(cfg))
    ev = cfg.evaluate
    for key in ("num_envs_max", "workers"):
        require(
            isinstance(ev[key], int) and ev[key] >= 1, f"evaluate.{key}", ev[key], "an integer >= 1"
        )
    require(ev.duration_scale > 0, "evaluate.duration_scale", ev.duration_scale, "a factor > 0")
    require(
        ev.trace_episodes is None or ev.trace_episodes >= 0,
        "evaluate.trace_episodes",
        ev.trace_episodes,
        "an integer >= 0",
    )
    require(ev.torque_bin_mps > 0, "evaluate.torque_bin_mps", ev.torque_bin_mps, "> 0 m/s")
    require(len(cfg.scenarios) > 0, "scenario", None, f"one of conf/scenario/: {_all_names()}")
    _scenarios(cfg, env)
    agents = _agents(cfg)
    if "trot" in agents:
        _trot_params(cfg)
    if "policy" in agents:
        policy_checkpoint(cfg, env)


def run(cfg: DictConfig) -> None:
    import torch

    cfg = trained_network(cfg, say=True)
    seed_everything(cfg.seed)
    torch.set_num_threads(int(cfg.evaluate.torch_threads))
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    scenarios = _scenarios(cfg, env_cfg)
    agents = _agents(cfg)
    payload = policy_checkpoint(cfg, env_cfg) if "policy" in agents else None
    trot_params = _trot_params(cfg) if "trot" in agents else None
    out = run_dir()
    save_config(cfg, out)
    console = Console()
    results: dict[str, dict[str, dict]] = {a: {} for a in agents}
    total = sum(s.steps * s.episodes * len(s.variants) for s in scenarios.values()) * len(agents)
    start = time.perf_counter()
    ev = cfg.evaluate
    with Progress(disable=not sys.stderr.isatty(), transient=True) as progress:
        bar = progress.add_task("evaluate", total=total)
        for agent in agents:
            job = AgentJob(
                agent=agent,
                plain=plain,
                env_cfg=env_cfg,
                seed=int(cfg.seed),
                num_envs_max=int(ev.num_envs_max),
                workers=int(ev.workers),
                settle_s=float(ev.settle_s),
                spawn_s=float(ev.spawn_s),
                torque_bin_mps=float(ev.torque_bin_mps),
                payload=payload,
                trot_params=trot_params,
                advance=lambda n: progress.advance(bar, n),
            )
            for name, scenario in scenarios.items():
                progress.update(bar, description=f"{agent} / {name}")
                hooks = extras.make(scenario, job.torque_bin_mps)
                results[agent][name] = _run_scenario(job, scenario, hooks, out / agent / name)
                table = _scenario_table(scenario, agent, out / agent / name, env_cfg, hooks)
                console.print(table)
    summary = {
        "stage": "evaluate",
        "seed": cfg.seed,
        "agents": agents,
        "checkpoint": None if payload is None else str(checkpoint_path(str(cfg.checkpoint))),
        "scenarios": list(scenarios),
        "kappa_limits": kappa_limit_text(env_cfg.constraints),
        "results": results,
        "wall_time_s": time.perf_counter() - start,
    }
    if len(scenarios) > 1 or len(agents) > 1:
        table = summaries.combined(results, scenarios)
        extras.write_csv(out / "combined.csv", table)
        text = summaries.markdown(table) + "\n" + violation_caption(env_cfg.constraints) + "\n"
        atomic_write(out / "combined.md", lambda p: p.write_text(text))
        console.print(summaries.rich_table(table.drop(columns="title"), "gcpo evaluate"))
        summary["combined"] = str(out / "combined.csv")
    write_json(out / "summary.json", summary)
    console.print(f"wrote {out}")


def _run_scenario(
    job: AgentJob, scenario: sc.Scenario, hooks: list[extras.Extra], where: Path
) -> dict:
    """Every variant of ``scenario`` for ``job.agent``; writes its files (``hooks`` theirs too),
    returns its headline."""
    agent, env_cfg = job.agent, job.env_cfg
    dt = env_cfg.control_dt
    settle, spawn = int(round(job.settle_s / dt)), int(round(job.spawn_s / dt))
    traced = scenario.trace_episodes
    groups: dict[tuple, list[int]] = {}
    for v, p in enumerate(scenario.variants):
        groups.setdefault(p.env_key(), []).append(v)
    episodes, summary, overall, traces = [], [], [], []
    batch_no = 0
    for members in groups.values():
        first = scenario.variants[members[0]]
        env_plain = sc.apply_to_env(job.plain, first)
        decim = sc.decimation(first, dt)
        slots = [(v, r) for v in members for r in range(scenario.episodes)]
        for lo in range(0, len(slots), job.num_envs_max):
            chunk = slots[lo : lo + job.num_envs_max]
            variant_ids = np.array([v for v, _ in chunk])
            replicas = np.array([r for _, r in chunk])
            seed = job.seed * 1000 + batch_no
            batch_no += 1

            def make_agent(n: int, env: EnvConfig, decim: int = decim):
                if agent == "policy":
                    return PolicyAgent(job.payload)
                return TrotAgent(env, n, dt * decim, job.trot_params)

            batch = run_batch(
                scenario,
                scenario.variants,
                variant_ids,
                replicas,
                env_plain,
                make_agent,
                decim,
                dt,
                job.workers,
                seed,
                job.advance,
            )
            e, s, o = metrics.tables(batch, scenario, env_cfg.constraints, settle, spawn)
            e["env"] += lo
            episodes.append(e)
            summary.append(s)
            overall.append(o)
            keep = np.ones(len(chunk), bool) if traced is None else replicas < traced
            if keep.any():
                t = metrics.trace(batch, keep)
                t["env"] += lo
                traces.append(t)
            for hook in hooks:
                hook.add(batch, spawn)
    fields = pd.DataFrame([p.as_row() for p in scenario.variants])
    fields.insert(0, "variant", range(len(fields)))
    fields.insert(1, "label", [p.label() for p in scenario.variants])

    def tag(frames: list[pd.DataFrame]) -> pd.DataFrame:
        frame = pd.concat(frames, ignore_index=True)
        frame = fields.merge(frame, on="variant")
        frame.insert(0, "scenario", scenario.name)
        frame.insert(0, "agent", agent)
        return frame

    episodes_df, summary_df, variants_df = tag(episodes), tag(summary), tag(overall)
    extras.write_csv(where / "episodes.csv", episodes_df)
    extras.write_csv(where / "summary.csv", summary_df)
    extras.write_csv(where / "variants.csv", variants_df)
    if traces:
        frame = pd.concat(traces, ignore_index=True)
        frame.insert(0, "scenario", scenario.name)
        frame.insert(0, "agent", agent)
        atomic_write(where / "traces.parquet", lambda p: frame.to_parquet(p, index=False))
    figures = summaries.headline(scenario, summary_df, variants_df)
    if figures.get("non_finite_episodes"):
        print(
            f"gcpo: warning: {agent} / {scenario.name}: {figures['non_finite_episodes']} "
            "episode(s) had NaN/Inf measurements; marked non_finite in episodes.csv and left "
            "out of every average",
            file=sys.stderr,
        )
    extra: dict = {}
    for hook in hooks:
        extra |= hook.write(where, variants_df)
    write_json(
        where / "summary.json",
        {
            "agent": agent,
            "scenario": scenario.name,
            "title": scenario.title,
            "seed": job.seed,
            "episodes_per_variant": scenario.episodes,
            "variants": [p.label() for p in scenario.variants],
            "headline": figures,
            "paper": scenario.paper,
            **extra,
        },
    )
    return figures


def _scenario_table(
    scenario: sc.Scenario, agent: str, where: Path, env: EnvConfig, hooks: list[extras.Extra]
):
    """Per variant and segment, the figures a person checks first (all of them: summary.csv),
    as two tables narrow enough for an 80-column terminal or a log file: tracking, then the κ
    violation rates (% of counted steps, each term's limit in the caption). The variant column
    is left out where a scenario has only one. A hook's own table replaces both."""
    for hook in hooks:
        own = hook.table(where, agent, scenario)
        if own is not None:
            return own
    frame = pd.read_csv(where / "summary.csv")
    rows = pd.DataFrame({"variant": frame["label"]} if frame["label"].nunique() > 1 else {})
    rows["command"] = [
        ",".join(f"{c:g}" for c in row)
        for row in frame[["command_forward", "command_lateral", "command_yaw_rate"]].values
    ]
    tracking = rows.assign(
        falls=frame["falls"],
        fwd=_fixed(frame["rms_forward"], 3),
        lat=_fixed(frame["rms_lateral"], 3),
        yaw=_fixed(frame["rms_yaw_rate"], 3),
        **{"feet %": _fixed(frame["two_feet_pct"], 1)},
        **{"Σ|τ|": _fixed(frame["summed_torque_mean_nm"], 0)},
    )
    short = {"joint_speed": "q̇", "joint_acceleration": "q̈", "foot_region": "foot"}
    short |= {"zmp": "ZMP", "foot_contacts": "contacts"}
    kappa = rows.assign(
        **{short[n]: _fixed(frame[f"violation_pct_{n}"], 2) for n in KAPPA_NAMES},
        **{"legs≥": frame["min_stance_legs"]},
    )
    return Group(
        summaries.narrow_table(
            tracking,
            f"{agent}: {scenario.title}",
            "RMS over each segment (m/s, rad/s); feet %: steps with >= 2 feet down; "
            "Σ|τ|: mean summed torque (N m)",
        ),
        summaries.narrow_table(
            kappa, f"{agent}: {scenario.title}, κ violations", violation_caption(env.constraints)
        ),
    )


def _fixed(values: pd.Series, digits: int) -> pd.Series:
    """Fixed decimals, "-" where a segment has no value (e.g. no counted step)."""
    return values.map(lambda v: "-" if pd.isna(v) else f"{v:.{digits}f}")


def violation_caption(c) -> str:
    """The κ limits the violation columns were counted against."""
    text = kappa_limit_text(c)
    return "κ violations, % of counted steps: " + "; ".join(f"{n}: {t}" for n, t in text.items())
