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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from gcpo_cli.env.protocol import ETA_NAMES, KAPPA_NAMES, obs_slices
from gcpo_cli.env.violations import kappa_rates
from gcpo_cli.errors import require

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
    """A small batch of environments kept for the whole run, evaluated on demand."""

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

    def close(self) -> None:
        self.env.close()
