"""``gcpo train``: Alg. 1 (gcpo), or its cppo / ppo ablations, from the command line.

The loop itself is :class:`gcpo_cli.rl.runner.Runner`'s. The run directory gets ``metrics.csv``
(one row per plan step: guided update or policy iteration; every ``train.eval.every`` policy
iterations also the deterministic evaluation's ``eval_*`` columns), ``checkpoints/last.pt``
every ``train.checkpoint_every`` policy iterations and at the end, ``checkpoints/best.pt`` (the
best evaluation so far: lowest worst-command settled forward RMS, no fall), ``summary.json``,
and with ``train.export=true`` the TorchScript and ONNX policy. Ctrl-C saves ``last.pt`` at the
last finished step and exits with code 130; ``resume=<run dir>`` continues from it into a new
run directory (networks, optimisers, counters and random streams exactly; the environments
start fresh episodes at the resume point, since simulator states are not checkpointed);
``resume=own`` continues in the job's own run directory when it already holds a checkpoint
(what a requeued SLURM job of a sweep needs) and starts afresh otherwise.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path

import pandas as pd
import torch
from omegaconf import DictConfig, OmegaConf
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.layout import obs_names
from gcpo_cli.env.workers import WorkerError
from gcpo_cli.errors import require
from gcpo_cli.hydra_app import require_batch, resolved
from gcpo_cli.hydra_configs import from_group
from gcpo_cli.reference.dataset import load_dataset
from gcpo_cli.rl.algorithm import AlgParams, plan
from gcpo_cli.rl.build import make_trainer, policy_arch, validate_algo
from gcpo_cli.rl.checkpoint import export, load_checkpoint, save_checkpoint
from gcpo_cli.rl.evaluation import (
    BackgroundEvaluation,
    EvalParams,
    PeriodicEvaluation,
    make_evaluation,
)
from gcpo_cli.rl.finite import NonFinite
from gcpo_cli.rl.runner import Runner
from gcpo_cli.rl.tensorboard import TensorBoardLog, require_tensorboard
from gcpo_cli.runs import run_dir, save_config, seed_everything, write_json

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


def _logger(cfg: DictConfig) -> str:
    """``train.logger``; a checkpoint saved before the key existed resumes with metrics.csv."""
    return str(cfg.train.get("logger", "csv"))


def _update_threads(cfg: DictConfig) -> int:
    """``train.update_threads``; a run saved before the key existed resumes on one, as it ran."""
    return int(cfg.train.get("update_threads", 1))


def eval_params(cfg: DictConfig) -> EvalParams:
    e = OmegaConf.to_container(cfg.train.eval, resolve=True)
    e["commands"] = tuple(tuple(float(x) for x in c) for c in e["commands"])
    e.setdefault("background", False)  # a run saved before the key existed resumes as it ran
    return from_group(EvalParams, e, "train.eval")


def validate(cfg: DictConfig) -> None:
    cfg = _own(cfg, None)
    if cfg.resume is not None:
        require(Path(str(cfg.resume)).is_dir(), "resume", cfg.resume, "a train run directory")
    cfg = _config(cfg)
    env = env_config(resolved(cfg))
    t = cfg.train
    require_batch(t, "train")
    require(isinstance(t.n_steps, int) and t.n_steps >= 1, "train.n_steps", t.n_steps, ">= 1")
    require(t.torch_threads >= 1, "train.torch_threads", t.torch_threads, "an integer >= 1")
    threads = _update_threads(cfg)
    require(threads >= 1, "train.update_threads", threads, "an integer >= 1")
    require(
        isinstance(t.checkpoint_every, int) and t.checkpoint_every >= 1,
        "train.checkpoint_every",
        t.checkpoint_every,
        "an integer >= 1",
    )
    loggers = ("csv", "tensorboard")
    logger = _logger(cfg)
    require(logger in loggers, "train.logger", logger, f"one of {list(loggers)}")
    if logger == "tensorboard":
        require_tensorboard()
    eval_params(cfg)
    validate_algo(cfg)
    if cfg.algo.name == "gcpo":
        load_dataset(t.reference, env.robot.digest())


def run(cfg: DictConfig) -> None:
    out = run_dir()
    cfg = _config(_own(cfg, out))
    seed_everything(cfg.seed)
    torch.set_num_threads(int(cfg.train.torch_threads))
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    t = cfg.train
    save_config(cfg, out)
    env = make_vector_env(int(t.num_envs), env_cfg, workers=int(t.workers))
    trainer = make_trainer(cfg, env, env_cfg, int(t.n_steps), _update_threads(cfg))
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

    def save(name: str, state: dict) -> None:
        info = {
            "plan_index": state["counters"]["plan_index"],
            "env_steps": state["counters"]["env_steps"],
            "obs_layout": obs_names(),  # gcpo evaluate refuses a policy that reads another
            "robot_digest": env_cfg.robot.digest(),
        }
        save_checkpoint(ckpt / name, state, arch, plain, info)

    params = eval_params(cfg)
    evaluation = make_evaluation(plain, params) if params.every > 0 else None
    wall = rows[-1]["wall_s"] if rows else 0.0
    runner = Runner(
        trainer,
        steps,
        out,
        save,
        int(t.checkpoint_every),
        evaluation,
        rows,
        wall,
        kept_dir=ckpt,
    )
    board = TensorBoardLog(out / "tensorboard") if _logger(cfg) == "tensorboard" else None
    if board is not None and cfg.resume is not None and Path(str(cfg.resume)) != out:
        for row in rows:  # a resume into a new directory: its metrics.csv starts with these
            board(row)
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

            def report(row: dict) -> None:
                if board is not None:  # the evaluation's figures: evaluated()
                    board({k: v for k, v in row.items() if not k.startswith("eval_")})
                live = _live(row)
                progress.update(bar, advance=1, live=live)
                if not tty:
                    where = f"[{row['plan_index'] + 1}/{len(steps)}]"
                    print(f"{where} {row['kind']:7s} {live}", flush=True)

            def evaluated(figures: dict) -> None:
                if board is not None:
                    board(figures)
                text = _eval_text(figures)
                progress.update(bar, live=text)
                if not tty:
                    print(f"[{figures['plan_index'] + 1}/{len(steps)}] eval    {text}", flush=True)

            runner.learn(report, evaluated)
    except KeyboardInterrupt:
        _close(env, evaluation, board)
        print(f"gcpo: interrupted; saved {ckpt / 'last.pt'} (resume={out})", file=sys.stderr)
        raise SystemExit(130) from None
    except (NonFinite, WorkerError) as exc:  # nothing of this step is kept or learnt from
        _close(env, evaluation, board)
        print(
            f"gcpo: training stopped at plan step {trainer.plan_index}: {exc}; last good state "
            f"(plan step {runner.good_state['counters']['plan_index']}) in {ckpt / 'last.pt'}",
            file=sys.stderr,
        )
        raise SystemExit(1) from None
    _close(env, evaluation, board)
    files = {}
    if t.export:
        files = {
            k: str(v)
            for k, v in zip(("torchscript", "onnx"), export(ckpt / "last.pt", out), strict=True)
        }
    write_json(out / "summary.json", _summary(cfg, runner, len(steps), ckpt, files))
    print(f"trained {trainer.iteration} policy iterations, {trainer.env_steps} env steps; {out}")


def _summary(cfg: DictConfig, runner: Runner, plan_steps: int, ckpt: Path, files: dict) -> dict:
    rows, trainer = runner.rows, runner.trainer
    last = [r for r in rows if r["kind"] != "guided"]
    evaluated = [r for r in rows if not pd.isna(r.get("eval_falls", float("nan")))]
    return {
        "stage": "train",
        "algo": cfg.algo.name,
        "seed": cfg.seed,
        "plan_steps": plan_steps,
        "policy_iterations": trainer.iteration,
        "env_steps": trainer.env_steps,
        "wall_s": runner.wall_s,
        "final": {k: v for k, v in (last[-1] if last else {}).items() if isinstance(v, float)},
        "final_eval": {
            k: v for k, v in (evaluated[-1] if evaluated else {}).items() if "eval" in k
        },
        "best_score": runner.best,
        "checkpoints": {"last": str(ckpt / "last.pt"), "best": str(ckpt / "best.pt")},
        **files,
    }


def _close(
    env,
    evaluation: PeriodicEvaluation | BackgroundEvaluation | None,
    board: TensorBoardLog | None,
) -> None:
    env.close()
    if evaluation is not None:
        evaluation.close()
    if board is not None:
        board.close()


def _live(row: dict) -> str:
    if row["kind"] == "guided":
        if row["guided_pairs"] == 0:
            return "guided: the reference set is used up"
        return f"guided: mse {row['guided_mse_before']:.4f} -> {row['guided_mse_after']:.4f}"
    text = (
        f"r/step {row['reward_mean']:+.3f}  v_x rms {row['tracking_rms_forward']:.3f}  "
        f"kl {row['approx_kl']:.4f}  term {row['terminations']:.0f}  "
        f"{row['steps_per_s']:.0f} steps/s"
    )
    return text


def _eval_text(figures: dict) -> str:
    return (
        f"eval of step {figures['plan_index'] + 1}: worst forward rms "
        f"{figures['eval_rms_forward_max']:.3f}, falls {figures['eval_falls']:.0f}"
    )
