"""``gcpo compare-sims``: the paper's simulator and actuator-model comparison ("Simulation").

For every simulator in ``compare.sims`` and every actuator model in ``compare.actuators``, PPO
with one set of hyperparameters and one seed learns the forward-sprint task
(gcpo_cli/compare/task.py) for ``compare.iterations`` iterations of 12 x 6400 = 76.8 k samples.
Training time counts rollouts and updates, not building the simulators; the time for the paper's
10 M steps is the measured rate extrapolated, and labelled so, unless a run trained that long.
Each run then drives its final policy (deterministic) for ``compare.gait.seconds`` and the gait
is summarised.

Run directory: ``runs/<sim>-<actuator>/`` with ``metrics.csv`` (one row per iteration: the
average discounted return, reward terms, rate), ``policy.pt`` (a training checkpoint of the
34-input policy) and ``gait.json``; then ``curves.csv`` (every run's reward curve), ``sims.csv``
/ ``.md`` (the paper's table shape, its figures beside ours), ``actuators.csv`` / ``.md``,
``summary.json`` and ``resolved_config.yaml``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import torch
from omegaconf import DictConfig, OmegaConf
from rich.console import Console
from rich.progress import Progress

from gcpo_cli.compare import tables
from gcpo_cli.compare.gait import gait_summary, run_policy
from gcpo_cli.compare.task import ForwardSprint, state_names
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.errors import GcpoError, require
from gcpo_cli.evaluate.summaries import markdown, rich_table
from gcpo_cli.hydra_app import require_batch, resolved
from gcpo_cli.hydra_configs import config_dir, from_group, group_option
from gcpo_cli.rl.algorithm import ScheduleStep
from gcpo_cli.rl.build import make_trainer, policy_arch
from gcpo_cli.rl.checkpoint import save_checkpoint
from gcpo_cli.rl.ppo import PPOParams
from gcpo_cli.rl.runner import Runner
from gcpo_cli.runs import atomic_write, run_dir, save_config, seed_everything, write_json


def _options(cfg: DictConfig, key: str, group: str) -> dict[str, dict]:
    """``compare.<key>`` (names of ``group`` options) -> each option's resolved section."""
    names = cfg.compare[key]
    ok = OmegaConf.is_list(names) and len(names) > 0 and all(isinstance(n, str) for n in names)
    require(ok, f"compare.{key}", names, f"a non-empty list of {group} config names")
    require(len(set(names)) == len(names), f"compare.{key}", list(names), "names without repeats")
    out = {}
    for name in names:
        try:
            out[name] = OmegaConf.to_container(group_option(group, name), resolve=True)
        except Exception:  # Hydra's MissingConfigException and friends: an unknown option
            known = sorted(p.stem for p in (config_dir() / group).glob("*.yaml"))
            raise GcpoError(
                f"compare.{key}: no {group} config '{name}' (conf/{group}/): expected names "
                f"such as {known}"
            ) from None
    return out


def variants(cfg: DictConfig) -> list[dict]:
    """One plain config per simulator x actuator model: the run's config with both swapped."""
    base = resolved(cfg)
    sims, actuators = _options(cfg, "sims", "sim"), _options(cfg, "actuators", "actuator")
    if cfg.compare.net_path is not None:  # a fitted network other than conf/actuator/net's
        for act in actuators.values():
            if act["type"] == "net":
                act["path"] = str(cfg.compare.net_path)
    return [
        {"sim": s, "actuator": a, "config": {**base, "sim": sim, "actuator": act}}
        for s, sim in sims.items()
        for a, act in actuators.items()
    ]


def validate(cfg: DictConfig) -> None:
    c = cfg.compare
    require(cfg.algo.name == "ppo", "algo.name", cfg.algo.name, "ppo (the paper compares PPO)")
    require_batch(c, "compare")
    for key in ("n_steps", "iterations", "paper_steps", "torch_threads"):
        require(isinstance(c[key], int) and c[key] >= 1, f"compare.{key}", c[key], ">= 1")
    g = c.gait
    require(g.seconds > 0, "compare.gait.seconds", g.seconds, "> 0")
    require(
        isinstance(g.num_envs, int) and g.num_envs >= 1, "compare.gait.num_envs", g.num_envs, ">= 1"
    )
    require(g.used_joint_speed >= 0, "compare.gait.used_joint_speed", g.used_joint_speed, ">= 0")
    require(
        c.sims_table_actuator in c.actuators,
        "compare.sims_table_actuator",
        c.sims_table_actuator,
        f"one of compare.actuators {list(c.actuators)}",
    )
    from_group(PPOParams, cfg.algo.ppo, "algo.ppo")
    for v in variants(cfg):
        env_config(v["config"])  # the network's file, ranges, backends: before any run starts


def _train(cfg: DictConfig, v: dict, out: Path, advance) -> dict:
    """PPO on one simulator x actuator model; writes its run folder, returns its figures."""
    c = cfg.compare
    env_cfg = env_config(v["config"])
    env = ForwardSprint(make_vector_env(int(c.num_envs), env_cfg, workers=int(c.workers)))
    trainer = make_trainer(cfg, env, env_cfg, int(c.n_steps))
    steps = [ScheduleStep("ppo", "a", k, 0.0) for k in range(int(c.iterations))]
    runner = Runner(trainer, steps, out)
    try:
        rows = runner.learn(lambda row: advance())
    finally:
        env.close()
    trained_s = sum(r["collect_s"] + r["update_s"] for r in rows)  # not building the simulators
    info = {"obs_layout": state_names(), "robot_digest": env_cfg.robot.digest()}
    arch = policy_arch(cfg, env)
    save_checkpoint(out / "policy.pt", trainer.state_dict(), arch, v["config"], info)

    gait_env = ForwardSprint(make_vector_env(int(c.gait.num_envs), env_cfg))
    try:
        steps = max(2, round(float(c.gait.seconds) / env_cfg.control_dt))
        trace = run_policy(trainer.policy.eval(), gait_env, steps, int(cfg.seed))
    finally:
        gait_env.close()
    gait = gait_summary(trace, env_cfg.control_dt, float(c.gait.used_joint_speed))
    write_json(out / "gait.json", gait)
    measured = trainer.env_steps >= int(c.paper_steps)
    rate = trainer.env_steps / trained_s
    return {
        "sim": v["sim"],
        "actuator": v["actuator"],
        "env_steps": trainer.env_steps,
        "train_s": trained_s,
        "steps_per_s": rate,
        "time_paper_steps_s": int(c.paper_steps) / rate,
        "time_basis": "measured" if measured else "extrapolated",
        "final_discounted_return": rows[-1]["discounted_return"],
        "gait": gait,
    }


def run(cfg: DictConfig) -> None:
    seed_everything(cfg.seed)
    torch.set_num_threads(int(cfg.compare.torch_threads))
    out = run_dir()
    save_config(cfg, out)
    console = Console()
    runs = variants(cfg)
    results, curves = [], []
    tty = sys.stderr.isatty()
    with Progress(disable=not tty, transient=True) as progress:
        bar = progress.add_task("compare-sims", total=len(runs) * int(cfg.compare.iterations))
        for v in runs:
            name = f"{v['sim']}-{v['actuator']}"
            progress.update(bar, description=f"compare-sims {name}")
            seed_everything(cfg.seed)  # every run starts from the same initial policy
            result = _train(cfg, v, out / "runs" / name, lambda: progress.advance(bar))
            results.append(result)
            metrics = pd.read_csv(out / "runs" / name / "metrics.csv")
            curves.append(
                metrics[["iteration", "env_steps", "discounted_return"]].assign(
                    sim=v["sim"], actuator=v["actuator"]
                )
            )
            if not tty:
                print(
                    f"{name}: {result['steps_per_s']:.0f} steps/s, return "
                    f"{result['final_discounted_return']:.3f}, forward "
                    f"{result['gait']['mean_forward_speed']:.3f} m/s",
                    flush=True,
                )
    c = cfg.compare
    sims = tables.sims_table(results, str(c.sims_table_actuator), int(c.paper_steps))
    actuators = tables.actuators_table(results)
    curve_frame = pd.concat(curves, ignore_index=True)
    for stem, frame in (("sims", sims), ("actuators", actuators), ("curves", curve_frame)):
        atomic_write(out / f"{stem}.csv", lambda p, f=frame: f.to_csv(p, index=False))
    for stem, frame in (("sims", sims), ("actuators", actuators)):
        atomic_write(out / f"{stem}.md", lambda p, f=frame: p.write_text(markdown(f)))
    write_json(
        out / "summary.json",
        {
            "stage": "compare-sims",
            "seed": cfg.seed,
            "samples_per_iteration": int(c.num_envs) * int(c.n_steps),
            "paper_training_time_s": tables.PAPER_TRAINING_TIME_S,
            "runs": results,
        },
    )
    console.print(rich_table(sims, f"simulators (actuator: {c.sims_table_actuator})"))
    console.print(rich_table(actuators, "actuator models"))
    console.print(f"wrote {out}")
