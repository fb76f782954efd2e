"""``gcpo train``: Alg. 1 (gcpo), or its cppo / ppo ablations, from the command line.

The run directory gets ``metrics.csv`` (one row per plan step: guided update or policy
iteration), ``checkpoints/last.pt`` every ``train.checkpoint_every`` policy iterations and at the
end, ``checkpoints/best.pt`` (highest mean reward per step), ``summary.json``, and with
``train.export=true`` the TorchScript and ONNX policy. Ctrl-C saves ``last.pt`` at the last
finished step and exits with code 130; ``resume=<run dir>`` continues from it exactly, into a new
run directory; ``resume=own`` continues in the job's own run directory when it already holds a
checkpoint (what a requeued SLURM job of a sweep needs) and starts afresh otherwise.
"""

from __future__ import annotations

import copy
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from omegaconf import DictConfig, OmegaConf
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from gcpo_cli.env.config import KAPPA_NAMES
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.layout import obs_names
from gcpo_cli.env.workers import WorkerError
from gcpo_cli.errors import require
from gcpo_cli.reference.dataset import load_dataset
from gcpo_cli.rl.algorithm import AlgParams, plan
from gcpo_cli.rl.checkpoint import build_policy, export, load_checkpoint, save_checkpoint
from gcpo_cli.rl.finite import NonFinite
from gcpo_cli.rl.guided import GuidedParams, ReferencePool
from gcpo_cli.rl.ppo import PPOParams
from gcpo_cli.rl.trainer import ConstraintParams, Curriculum, Trainer
from gcpo_cli.runs import atomic_write, run_dir, save_config, seed_everything, write_json
from gcpo_cli.stage import require_batch, resolved

OWN = "own"  # resume=own: continue in this job's own run directory if it holds a checkpoint


def _own(cfg: DictConfig, out: Path | None) -> DictConfig:
    """``resume=own`` made concrete: this run directory when it already holds
    ``checkpoints/last.pt`` (a SLURM job requeued after pre-emption), else a fresh start.
    Before Hydra has made the run directory (``out`` None) it validates as a fresh start."""
    if cfg.resume != OWN:
        return cfg
    cfg = copy.deepcopy(cfg)
    mine = out is not None and (out / "checkpoints" / "last.pt").is_file()
    cfg.resume = str(out) if mine else None
    return cfg


def _config(cfg: DictConfig) -> DictConfig:
    """The run's config: the checkpoint's own when resuming (so the run continues unchanged)."""
    if cfg.resume is None:
        return cfg
    payload = load_checkpoint(Path(str(cfg.resume)) / "checkpoints" / "last.pt")
    saved = OmegaConf.create(payload["config"])
    saved.resume = cfg.resume
    return saved


def validate(cfg: DictConfig) -> None:
    cfg = _own(cfg, None)
    if cfg.resume is not None:
        require(Path(str(cfg.resume)).is_dir(), "resume", cfg.resume, "a train run directory")
    cfg = _config(cfg)
    env_config(resolved(cfg))
    t, a = cfg.train, cfg.algo
    require_batch(t, "train")
    require(a.name in ("ppo", "cppo", "gcpo"), "algo.name", a.name, "one of ppo, cppo, gcpo")
    require(isinstance(t.n_steps, int) and t.n_steps >= 1, "train.n_steps", t.n_steps, ">= 1")
    require(t.torch_threads >= 1, "train.torch_threads", t.torch_threads, "an integer >= 1")
    s = AlgParams(name=a.name, **a.schedule)
    require(s.outer_iterations >= 0, "algo.schedule.outer_iterations", s.outer_iterations, ">= 0")
    require(s.hard_iterations >= 0, "algo.schedule.hard_iterations", s.hard_iterations, ">= 0")
    require(s.lambda_d <= 0, "algo.schedule.lambda_d", s.lambda_d, "<= 0 (alpha decays)")
    for key in ("zeta", "limits"):
        names = sorted(a.constraints[key])
        require(names == sorted(KAPPA_NAMES), f"algo.constraints.{key}", names, f"{KAPPA_NAMES}")
    bad = [h for h in a.constraints.hard if h not in KAPPA_NAMES]
    require(not bad, "algo.constraints.hard", bad, f"names from {KAPPA_NAMES}")
    PPOParams(**a.ppo)
    GuidedParams(**a.guided)
    if a.name == "gcpo":
        load_dataset(t.reference, env_config(resolved(cfg)).robot.digest())


def policy_arch(cfg: DictConfig, env) -> dict:
    """The ``policy`` config plus the size of the state it reads, as checkpoints store it."""
    obs_dim = int(env.single_observation_space.shape[0])
    return {**OmegaConf.to_container(cfg.policy, resolve=True), "obs_dim": obs_dim}


def make_trainer(cfg: DictConfig, env, env_cfg, n_steps: int) -> Trainer:
    """The Trainer for ``cfg.algo`` and ``cfg.policy`` on ``env`` (also used by compare-sims)."""
    a = cfg.algo
    policy = build_policy(policy_arch(cfg, env), env_cfg.robot.nominal_q)
    pool = None
    if a.name == "gcpo":
        obs, actions, _ = load_dataset(cfg.train.reference, env_cfg.robot.digest())
        pool = ReferencePool(obs, actions, np.random.default_rng(cfg.seed))
    c = a.constraints
    constraints = ConstraintParams(
        zeta=np.array([c.zeta[k] for k in KAPPA_NAMES], dtype=float),
        limits=np.array([c.limits[k] for k in KAPPA_NAMES], dtype=float),
        hard=np.array([k in c.hard for k in KAPPA_NAMES]),
        indicator=bool(c.indicator),
        eta_terminal_reward=float(c.eta.terminal_reward),
        eta_max_discard=int(c.eta.max_discard),
        backtrack_shrink=float(c.backtrack.shrink),
        backtrack_steps=int(c.backtrack.steps),
    )
    k = a.curriculum
    curriculum = Curriculum(k.noise.start, k.noise.exponent, k.reward.start, k.reward.exponent)
    return Trainer(
        env,
        policy,
        n_steps,
        PPOParams(**a.ppo),
        float(a.lr),
        constraints,
        curriculum,
        GuidedParams(**a.guided),
        pool,
        int(cfg.seed),
    )


def _check_finite(trainer: Trainer, row: dict) -> None:
    """The step's statistics and the updated weights (its inputs were checked by the trainer)."""
    for key, value in row.items():
        if isinstance(value, float) and math.isinf(value):
            raise NonFinite(f"{key} is {value}")
        if key in ("loss", "value_loss", "surrogate", "reward_mean") and math.isnan(value):
            raise NonFinite(f"{key} is NaN")
    for name, p in trainer.policy.named_parameters():
        if not torch.isfinite(p).all():
            raise NonFinite(f"parameter {name} holds NaN/Inf")


def run(cfg: DictConfig) -> None:
    out = run_dir()
    cfg = _config(_own(cfg, out))
    seed_everything(cfg.seed)
    torch.set_num_threads(int(cfg.train.torch_threads))
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    t = cfg.train
    save_config(cfg, out)
    env = make_vector_env(int(t.num_envs), plain, workers=int(t.workers))
    trainer = make_trainer(cfg, env, env_cfg, int(t.n_steps))
    rows: list[dict] = []
    if cfg.resume is not None:
        previous = Path(str(cfg.resume))
        for stray in (out / "checkpoints").glob(".*.pt.*"):  # a SIGKILL mid-write left it
            stray.unlink(missing_ok=True)
        trainer.load_state_dict(load_checkpoint(previous / "checkpoints" / "last.pt")["trainer"])
        if (previous / "metrics.csv").is_file():
            rows = pd.read_csv(previous / "metrics.csv").to_dict("records")
            rows = [r for r in rows if r["plan_index"] < trainer.plan_index]
    steps = plan(AlgParams(name=cfg.algo.name, **cfg.algo.schedule), t.n_steps * t.num_envs)
    arch = policy_arch(cfg, env)
    ckpt = out / "checkpoints"
    best = -np.inf if not rows else max(r.get("reward_mean", -np.inf) for r in rows)
    good_state = copy.deepcopy(trainer.state_dict())  # a snapshot, not the live tensors

    def checkpoint(name: str, state: dict) -> None:
        info = {
            "plan_index": state["counters"]["plan_index"],
            "env_steps": state["counters"]["env_steps"],
            "obs_layout": obs_names(),  # gcpo evaluate refuses a policy that reads another
            "robot_digest": env_cfg.robot.digest(),
        }
        save_checkpoint(ckpt / name, state, arch, plain, info)

    start = time.perf_counter() - (rows[-1]["wall_s"] if rows else 0.0)
    tty = sys.stderr.isatty()
    columns = [
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        TextColumn("{task.fields[live]}"),
    ]
    try:
        with Progress(*columns, disable=not tty) as progress:
            bar = progress.add_task(
                f"train {cfg.algo.name}", total=len(steps), completed=trainer.plan_index, live=""
            )
            while trainer.plan_index < len(steps):
                index = trainer.plan_index
                step = steps[index]
                tick = time.perf_counter()
                if step.kind == "guided":
                    row = trainer.guided(step.it_max)
                else:
                    row = trainer.policy_optimization(step.kind)
                took = time.perf_counter() - tick
                row = {
                    "plan_index": index,
                    "kind": step.kind,
                    "phase": step.phase,
                    "outer_t": step.t,
                    "alpha": step.alpha,
                    "iteration": trainer.iteration,
                    "env_steps": trainer.env_steps,
                    "wall_s": time.perf_counter() - start,
                    "steps_per_s": (t.n_steps * t.num_envs / took)
                    if step.kind != "guided"
                    else 0.0,
                    **row,
                }
                _check_finite(trainer, row)
                trainer.plan_index += 1
                good_state = copy.deepcopy(trainer.state_dict())  # a snapshot, not the live tensors
                rows.append(row)
                atomic_write(
                    out / "metrics.csv", lambda p: pd.DataFrame(rows).to_csv(p, index=False)
                )
                live = _live(row)
                progress.update(bar, advance=1, live=live)
                if not tty:
                    print(f"[{index + 1}/{len(steps)}] {step.kind:7s} {live}", flush=True)
                if step.kind != "guided":
                    if row["reward_mean"] > best:
                        best = row["reward_mean"]
                        checkpoint("best.pt", good_state)
                    if trainer.iteration % int(t.checkpoint_every) == 0:
                        checkpoint("last.pt", good_state)
    except KeyboardInterrupt:
        checkpoint("last.pt", good_state)
        env.close()
        print(f"gcpo: interrupted; saved {ckpt / 'last.pt'} (resume={out})", file=sys.stderr)
        raise SystemExit(130) from None
    except (NonFinite, WorkerError) as exc:  # nothing of this step is kept or learnt from
        checkpoint("last.pt", good_state)
        env.close()
        print(
            f"gcpo: training stopped at plan step {trainer.plan_index}: {exc}; last good state "
            f"(plan step {good_state['counters']['plan_index']}) in {ckpt / 'last.pt'}",
            file=sys.stderr,
        )
        raise SystemExit(1) from None
    env.close()
    checkpoint("last.pt", good_state)
    files = {}
    if t.export:
        files = {
            k: str(v)
            for k, v in zip(("torchscript", "onnx"), export(ckpt / "last.pt", out), strict=True)
        }
    last = [r for r in rows if r["kind"] != "guided"]
    summary = {
        "stage": "train",
        "algo": cfg.algo.name,
        "seed": cfg.seed,
        "plan_steps": len(steps),
        "policy_iterations": trainer.iteration,
        "env_steps": trainer.env_steps,
        "wall_s": time.perf_counter() - start,
        "final": {k: v for k, v in (last[-1] if last else {}).items() if isinstance(v, float)},
        "best_reward_mean": best,
        "checkpoints": {"last": str(ckpt / "last.pt"), "best": str(ckpt / "best.pt")},
        **files,
    }
    write_json(out / "summary.json", summary)
    print(f"trained {trainer.iteration} policy iterations, {trainer.env_steps} env steps; {out}")


def _live(row: dict) -> str:
    if row["kind"] == "guided":
        if row["guided_pairs"] == 0:
            return "guided: the reference set is used up"
        return f"guided: mse {row['guided_mse_before']:.4f} -> {row['guided_mse_after']:.4f}"
    return (
        f"r/step {row['reward_mean']:+.3f}  v_x rms {row['tracking_rms_forward']:.3f}  "
        f"kl {row['approx_kl']:.4f}  term {row['terminations']:.0f}  "
        f"{row['steps_per_s']:.0f} steps/s"
    )
