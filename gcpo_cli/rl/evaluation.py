"""The deterministic evaluation a training run makes of its policy every few iterations.

Learning is judged by what the policy does, not by its training rollouts (stochastic actions,
randomised robots, noise): every ``train.eval.every`` policy iterations the policy's mean action
drives the nominal robot (no randomisation, no noise, η terminations off: only a fall ends an
episode) from the same seeded start for ``seconds`` at each command of ``commands``
(``envs_per_command`` environments each, in this process) — after ``stand_s`` seconds of a zero
command where that is set, so that the policy must also start from standing still, as in
``gcpo evaluate scenario=tracking`` — and the figures go into that
iteration's row of ``metrics.csv`` as ``eval_*`` columns: per command the settled forward RMS
(``settle_s`` after the command; a fallen environment's steps from its fall on are left out)
and the falls; over all of them the share of steps on two or more feet and the κ violation
rates, by the one definition of :mod:`gcpo_cli.env.violations`. "Steps to threshold" is read
from these columns.

With ``background`` (the default) the evaluation runs in a child process at idle priority
(:class:`BackgroundEvaluation`): training goes on while it runs, on the CPU time the training
leaves idle (the stepping processes wait on each other, the workers on the updates), and its
figures join their iteration's row when they are done. In this process it cost ~13 % of a
training run's wall time (BENCHMARKS.md "Training throughput"). The figures are the same
either way: the same policy, environments and seed.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import pickle
import signal
import time
from dataclasses import dataclass
from multiprocessing.connection import Connection

import numpy as np
import torch

from gcpo_cli.env.protocol import ETA_NAMES, KAPPA_NAMES, obs_slices
from gcpo_cli.env.violations import kappa_rates
from gcpo_cli.errors import RunFailure, require

_FALL = ETA_NAMES.index("fall")
_CMD = obs_slices()["command"]


@dataclass(frozen=True)
class EvalParams:
    """``train.eval``, every key required (conf/train.yaml holds the values)."""

    every: int
    commands: tuple[tuple[float, float, float], ...]
    seconds: float
    settle_s: float
    stand_s: float
    envs_per_command: int
    seed: int
    keep: int
    background: bool

    def __post_init__(self) -> None:
        require(self.every >= 0, "train.eval.every", self.every, "an integer >= 0 (0: off)")
        require(self.seconds > self.settle_s >= 0, "train.eval.seconds", self.seconds, "> settle_s")
        require(self.stand_s >= 0, "train.eval.stand_s", self.stand_s, "a duration >= 0 s")
        require(
            self.envs_per_command >= 1,
            "train.eval.envs_per_command",
            self.envs_per_command,
            "an integer >= 1",
        )
        require(self.keep >= 0, "train.eval.keep", self.keep, "an integer >= 0 (0: none)")
        ok = len(self.commands) > 0 and all(len(c) == 3 for c in self.commands)
        require(ok, "train.eval.commands", self.commands, "a list of [forward, lateral, yaw_rate]")


def command_label(command) -> str:
    return "_".join(f"{c:g}" for c in command)


def eval_config(plain: dict) -> dict:
    """The run's config with the evaluation's changes: nominal robot, no noise, η off, and
    each episode's command held (a task that resamples commands would replace them)."""
    from omegaconf import OmegaConf

    from gcpo_cli.hydra_configs import group_option

    out = {**plain}
    out["randomization"] = OmegaConf.to_container(group_option("randomization", "none"))
    constraints = {**plain["constraints"], "eta": {**plain["constraints"]["eta"], "enabled": False}}
    out["constraints"] = constraints
    return out


class PeriodicEvaluation:
    """A small batch of environments kept for the whole run, evaluated on demand: called, or
    through ``submit`` / ``poll`` / ``wait`` (at once, in this process), the interface the
    runner uses for this and :class:`BackgroundEvaluation` alike."""

    def __init__(self, plain: dict, p: EvalParams) -> None:
        from gcpo_cli.env.batched import BatchedANYmalEnv
        from gcpo_cli.env.factory import env_config

        self.p = p
        cfg = eval_config(plain)
        self.dt = float(cfg["sim"]["control_dt"])
        self.stand = int(round(p.stand_s / self.dt))
        self.steps = self.stand + int(round(p.seconds / self.dt))
        cfg["task"] = {**cfg["task"], "max_episode_steps": self.steps + 1, "resample_s": None}
        self.commands = np.repeat(np.asarray(p.commands, dtype=float), p.envs_per_command, 0)
        self.env = BatchedANYmalEnv(env_config(cfg), len(self.commands), autoreset=False)
        self._done: list[tuple[int, dict[str, float]]] = []

    def __call__(self, policy) -> dict[str, float]:
        p, n = self.p, len(self.commands)
        first = self.commands if self.stand == 0 else np.zeros_like(self.commands)
        obs, _ = self.env.reset(seed=p.seed, options={"command": first})
        alive = np.ones(n, dtype=bool)
        fell = np.zeros(n, dtype=bool)
        settle = self.stand + int(round(p.settle_s / self.dt))
        err, counted, costs, two_feet = [], [], [], []
        for t in range(self.steps):
            if t == self.stand > 0:
                self.env.set_command(self.commands)
                obs[:, _CMD] = self.commands
            with torch.no_grad():
                action = policy.mean(torch.as_tensor(obs)).numpy()
            obs, _, terminated, _, info = self.env.step(action)
            fell |= terminated & info["eta"][:, _FALL]
            alive &= ~fell
            if t >= settle:
                err.append(info["base_twist"][:, 0] - self.commands[:, 0])
                counted.append(alive.copy())
                costs.append(info["costs"])
                two_feet.append(info["contacts"].sum(axis=1) >= 2)
        err, counted = np.stack(err), np.stack(counted)
        out: dict[str, float] = {}
        per = p.envs_per_command
        for k, command in enumerate(p.commands):
            cols = slice(k * per, (k + 1) * per)
            e, m = err[:, cols], counted[:, cols]
            label = command_label(command)
            rms = float(np.sqrt(np.mean(e[m] ** 2))) if m.any() else np.nan
            out[f"eval_rms_forward_{label}"] = rms
            out[f"eval_falls_{label}"] = float(fell[cols].sum())
        out["eval_falls"] = float(fell.sum())
        feet = np.stack(two_feet)[counted]
        out["eval_two_feet_pct"] = float(100 * feet.mean()) if feet.size else np.nan
        rates = kappa_rates(np.stack(costs), counted)
        out.update({f"eval_kappa_{k}_pct": 100 * rates[k] for k in KAPPA_NAMES})
        rms = [out[f"eval_rms_forward_{command_label(c)}"] for c in p.commands]
        out["eval_rms_forward_max"] = float(np.inf if np.isnan(rms).any() else max(rms))
        return out

    def submit(self, tag: int, policy) -> None:
        tick = time.perf_counter()
        figures = self(policy)
        self._done.append((tag, {**figures, "eval_s": time.perf_counter() - tick}))

    def poll(self) -> list[tuple[int, dict[str, float]]]:
        """The evaluations finished since the last call, as (tag, figures)."""
        done, self._done = self._done, []
        return done

    def wait(self) -> list[tuple[int, dict[str, float]]]:
        return self.poll()

    def close(self) -> None:
        self.env.close()


def _idle_priority() -> None:
    """Run only on CPU time nothing else wants (Linux SCHED_IDLE; elsewhere the lowest nice)."""
    if hasattr(os, "sched_setscheduler") and hasattr(os, "SCHED_IDLE"):
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    else:
        os.nice(19)


def _evaluate_in_background(conn: Connection, plain: dict, p: EvalParams) -> None:
    _idle_priority()
    torch.set_num_threads(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    evaluation = PeriodicEvaluation(plain, p)
    try:
        while (request := conn.recv()) is not None:
            tag, policy = request
            try:
                evaluation.submit(tag, pickle.loads(policy))
            except Exception as exc:  # the simulator or the policy raised: report, then stop
                conn.send((tag, f"{type(exc).__name__}: {exc}"))
                break
            conn.send(evaluation.poll()[0])
    except (EOFError, KeyboardInterrupt):  # the parent went away
        pass
    finally:
        evaluation.close()
        conn.close()


class BackgroundEvaluation:
    """:class:`PeriodicEvaluation` in a child process at idle priority: ``submit`` hands it a
    copy of the policy and returns at once; ``poll`` gives the evaluations finished so far,
    ``wait`` all of them, in the order submitted."""

    def __init__(self, plain: dict, p: EvalParams) -> None:
        self.p = p
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_evaluate_in_background, args=(child, plain, p), daemon=True
        )
        self._proc.start()
        child.close()
        self._pending = 0

    def submit(self, tag: int, policy) -> None:
        # by value, now: through a pipe torch would share the tensors' memory, and the next
        # update would change the policy under the evaluation
        self._conn.send((tag, pickle.dumps(policy)))
        self._pending += 1

    def _receive(self) -> tuple[int, dict[str, float]]:
        while not self._conn.poll(1.0):
            if not self._proc.is_alive():
                raise RunFailure(
                    f"the background evaluation (pid {self._proc.pid}) died "
                    f"(exit code {self._proc.exitcode})"
                )
        tag, figures = self._conn.recv()
        self._pending -= 1
        if isinstance(figures, str):
            raise RunFailure(f"the background evaluation failed: {figures}")
        return tag, figures

    def poll(self) -> list[tuple[int, dict[str, float]]]:
        done = []
        while self._pending and self._conn.poll(0):
            done.append(self._receive())
        return done

    def wait(self) -> list[tuple[int, dict[str, float]]]:
        return [self._receive() for _ in range(self._pending)]

    def close(self) -> None:
        """Stop the child; an evaluation still running (a stopped run's) is not waited for."""
        if self._pending:
            self._proc.terminate()
        else:
            with contextlib.suppress(BrokenPipeError, OSError):  # it may have gone already
                self._conn.send(None)
        self._proc.join(timeout=5)
        if self._proc.is_alive():
            self._proc.kill()
        self._conn.close()


def make_evaluation(plain: dict, p: EvalParams) -> PeriodicEvaluation | BackgroundEvaluation:
    """``train.eval``'s evaluation: in a child process with ``background``, else in this one."""
    return BackgroundEvaluation(plain, p) if p.background else PeriodicEvaluation(plain, p)
