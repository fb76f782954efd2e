"""The one training loop: plan step -> log -> evaluate -> save, for every stage that trains.

``gcpo train`` (Alg. 1's plan), ``gcpo compare-sims`` (a plan of PPO iterations) and the tests
run their training through :meth:`Runner.learn`, in the manner of rsl_rl's
``OnPolicyRunner.learn``: each plan step is a guided update or a policy iteration of the
:class:`~gcpo_cli.rl.trainer.Trainer`; its row (the step's statistics, and every
``eval.every`` policy iterations the deterministic evaluation's ``eval_*`` figures) is checked
for NaN/Inf, appended to ``metrics.csv`` (atomically, every step), and checkpoints are written:
``last.pt`` every ``checkpoint_every`` policy iterations and when the loop stops for any reason,
``best.pt`` at the best score so far (the evaluation's worst settled forward RMS when there is
an evaluation, else the mean reward per step), and with ``eval.keep`` = k the k best-scored
evaluated policies as ``eval_<environment steps>.pt`` (the rest deleted as they drop out): a
short periodic evaluation picks single checkpoints unreliably (measured: the best one of a
learning benchmark stood over 8 episodes of the tracking scenario), so a longer evaluation can
choose among these. A snapshot of the state after the last finished step is kept, so a stop
(Ctrl-C, a NaN, a dead worker) never saves half a step.

An evaluation may finish after its step (``train.eval.background``): its figures then join
their row, and the checkpoints it decides are written from the state of that step, when they
arrive; the loop waits for the last ones before it ends. A stop discards those still running.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from gcpo_cli.rl.algorithm import ScheduleStep
from gcpo_cli.rl.evaluation import BackgroundEvaluation, PeriodicEvaluation
from gcpo_cli.rl.finite import NonFinite
from gcpo_cli.rl.trainer import Trainer
from gcpo_cli.runs import atomic_write

Save = Callable[[str, dict], None]  # (checkpoint file name, trainer state) -> written
Report = Callable[[dict], None]


def check_finite(trainer: Trainer, row: dict) -> None:
    """A step's statistics and the updated weights (its inputs were checked by the trainer)."""
    for key, value in row.items():
        if isinstance(value, float) and math.isinf(value) and not key.startswith("eval_"):
            raise NonFinite(f"{key} is {value}")
        if key in ("loss", "value_loss", "surrogate", "reward_mean") and math.isnan(value):
            raise NonFinite(f"{key} is NaN")
    for name, p in trainer.policy.named_parameters():
        if not torch.isfinite(p).all():
            raise NonFinite(f"parameter {name} holds NaN/Inf")


def score(row: dict, evaluated: bool) -> float | None:
    """What ``best.pt`` maximises: in a run with periodic evaluations, minus the evaluation's
    worst settled forward RMS (a fall counts as infinitely bad), on the rows that have one;
    without evaluations, the mean training reward per step. Never both in one run: rewards
    (+0.6 per step) outscored every evaluation (-0.06) and best.pt was the policy of the
    highest-reward row, not of the best evaluation (measured: plan step 108 of the learning
    benchmark, where its best evaluation was step 24)."""
    if evaluated:
        if "eval_rms_forward_max" not in row:
            return None
        return -row["eval_rms_forward_max"] - 1e3 * row["eval_falls"]
    if row["kind"] != "guided":
        return row["reward_mean"]
    return None


def kept_name(env_steps: int) -> str:
    """The file the policy evaluated at ``env_steps`` is kept in (``eval.keep``)."""
    return f"eval_{int(env_steps)}.pt"


def _ranked(kept: list[tuple[float, int]]) -> list[tuple[float, int]]:
    """(score, environment steps), best score first; of equal scores the earlier policy, as
    ``best.pt`` keeps it."""
    return sorted(kept, key=lambda entry: (-entry[0], entry[1]))


class Runner:
    def __init__(
        self,
        trainer: Trainer,
        steps: list[ScheduleStep],
        out: Path,
        save: Save | None = None,
        checkpoint_every: int = 10,
        evaluation: PeriodicEvaluation | BackgroundEvaluation | None = None,
        rows: list[dict] | None = None,
        wall_offset: float = 0.0,
        kept_dir: Path | None = None,
    ) -> None:
        self.trainer, self.steps, self.out = trainer, steps, out
        self.save, self.checkpoint_every = save, checkpoint_every
        self.evaluation = evaluation
        self.rows = list(rows or [])
        self.wall_offset = wall_offset
        self._evaluated_run = evaluation is not None and evaluation.p.every > 0
        scores = [s for s in (score(r, self._evaluated_run) for r in self.rows) if s is not None]
        self.best = max(scores) if scores else -np.inf
        # eval.keep: the k best evaluated policies, in kept_dir (on a resume: those still there)
        self.kept_dir = kept_dir
        self.keep = (
            0 if evaluation is None or save is None or kept_dir is None else evaluation.p.keep
        )
        scored = [(score(r, self._evaluated_run), int(r["env_steps"])) for r in self.rows]
        kept = [(s, n) for s, n in scored if s is not None and self.keep]
        kept = [(s, n) for s, n in kept if (kept_dir / kept_name(n)).is_file()]
        self.kept = _ranked(kept)[: self.keep]
        self.good_state = copy.deepcopy(trainer.state_dict())  # a snapshot, not live tensors
        self._evaluating: dict[int, dict] = {}  # row index -> the state its evaluation judges
        self._on_evaluation: Report = lambda figures: None
        self._started = time.perf_counter()

    def _due(self, step: ScheduleStep) -> bool:
        every = 0 if self.evaluation is None else self.evaluation.p.every
        t = self.trainer
        last = t.plan_index == len(self.steps) - 1
        return every > 0 and step.kind != "guided" and (t.iteration % every == 0 or last)

    def step(self) -> dict:
        """Run the next plan step; returns its row (already in metrics.csv)."""
        t = self.trainer
        index = t.plan_index
        step = self.steps[index]
        start = time.perf_counter()
        if step.kind == "guided":
            stats = t.guided(step.it_max)
        else:
            stats = t.policy_optimization(step.kind, step.alpha)
        took = time.perf_counter() - start
        due = self._due(step)
        row = {
            "plan_index": index,
            "kind": step.kind,
            "phase": step.phase,
            "outer_t": step.t,
            "alpha": step.alpha,
            "iteration": t.iteration,
            "env_steps": t.env_steps,
            "steps_per_s": (t.n_steps * t.env.num_envs / took) if step.kind != "guided" else 0.0,
            **stats,
        }
        check_finite(t, row)
        t.plan_index += 1
        self.good_state = copy.deepcopy(t.state_dict())
        if due:
            self._evaluating[len(self.rows)] = self.good_state
            self.evaluation.submit(len(self.rows), t.policy)
        row["wall_s"] = self.wall_offset + time.perf_counter() - self._started
        self.rows.append(row)
        if self.evaluation is not None:
            self._evaluated(self.evaluation.poll())
        # the row before the last.pt that holds its step: a kill between the two then leaves a
        # row that a resume drops (rows at or past the checkpoint's plan index), never a
        # checkpoint past rows metrics.csv lacks (measured: a SIGKILL there lost row 11 of 12)
        self._write_metrics()
        self._checkpoints(row)
        return row

    def _evaluated(self, done: list[tuple[int, dict]]) -> None:
        """Evaluation figures into their rows, and the checkpoints they decide."""
        for index, figures in done:
            row = self.rows[index]
            row.update(figures)
            state = self._evaluating.pop(index)
            s = score(row, self._evaluated_run)
            if self.save is not None and s is not None:
                if s > self.best:
                    self.best = s
                    self.save("best.pt", state)
                if self.keep:
                    self._keep(s, int(row["env_steps"]), state)
            self._on_evaluation({"plan_index": row["plan_index"], **figures})

    def _write_metrics(self) -> None:
        atomic_write(
            self.out / "metrics.csv", lambda p: pd.DataFrame(self.rows).to_csv(p, index=False)
        )

    def _checkpoints(self, row: dict) -> None:
        """last.pt, and in a run without evaluations best.pt (the evaluated ones: _evaluated)."""
        if self.save is None:
            return
        s = None if self._evaluated_run else score(row, False)
        if s is not None and s > self.best:
            self.best = s
            self.save("best.pt", self.good_state)
        if row["kind"] != "guided" and self.trainer.iteration % self.checkpoint_every == 0:
            self.save("last.pt", self.good_state)

    def _keep(self, s: float, env_steps: int, state: dict) -> None:
        ranked = _ranked([*self.kept, (s, env_steps)])
        self.kept, dropped = ranked[: self.keep], ranked[self.keep :]
        if (s, env_steps) in self.kept:
            self.save(kept_name(env_steps), state)
        for _, old in dropped:
            (self.kept_dir / kept_name(old)).unlink(missing_ok=True)

    def learn(
        self, progress: Report = lambda row: None, evaluated: Report | None = None
    ) -> list[dict]:
        """Every remaining plan step; ``last.pt`` holds the last finished one however the loop
        ends (the exception, if any, goes on to the caller). ``progress`` gets each step's row
        as it ends, ``evaluated`` each evaluation's figures (with the row's ``plan_index``) as
        they arrive."""
        self._started = time.perf_counter()
        if evaluated is not None:
            self._on_evaluation = evaluated
        if self.rows and self.trainer.plan_index >= len(self.steps):
            self._write_metrics()  # a resume of a finished run: its directory gets the record too
        try:
            while self.trainer.plan_index < len(self.steps):
                progress(self.step())
            if self.evaluation is not None:  # the evaluations still running
                self._evaluated(self.evaluation.wait())
                self._write_metrics()
        finally:
            if self.save is not None:
                self.save("last.pt", self.good_state)
        return self.rows

    @property
    def wall_s(self) -> float:
        return self.wall_offset + time.perf_counter() - self._started
