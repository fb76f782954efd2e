"""Drive data from the simulated robot: the drive model under the motions a policy will ask of it.

``gcpo fit-actuator``'s collection step. It lives beside that stage, not in ``actuator/``: it
drives the environment, which is built on the actuator models (imports run one way).

Three scenarios run one after another on ``num_envs`` robots, each logging at every control step
the target sent to the drive, the joint position and velocity it saw, and the torque it gave:

- ``hang``: the base held in the air, every joint excited independently by random steps and
  chirps (a test rig: large errors and fast motions without ground contact);
- ``stand``: on the ground, the same excitation at ``stand_scale`` of the amplitude around the
  standing pose (loaded joints);
- ``trot``: the trot controller with random commands from the task's ranges (the gait).

No-go (eta) terminations are off, so that only real falls end a stretch; a fall starts a new
segment, as the history of a drive does not carry over a reset.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from rich.progress import Progress

from gcpo_cli.actuator.logs import SIGNALS, DriveSegment
from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.batched import BatchedANYmalEnv
from gcpo_cli.env.layout import obs_slices
from gcpo_cli.env.settings import EnvConfig


@dataclass(frozen=True)
class CollectParams:
    """``fit_actuator.collect``, every key required (conf/fit_actuator.yaml holds the values)."""

    num_envs: int
    hang_s: float
    stand_s: float
    trot_s: float
    hang_height: float
    step_amplitude: float
    chirp_amplitude: float
    chirp_hz: tuple[float, float]
    piece_s: tuple[float, float]
    stand_scale: float
    command_s: float


def excitation(
    rng: np.random.Generator, steps: int, n: int, dt: float, p: CollectParams
) -> np.ndarray:
    """(steps, n, 12) joint offsets: pieces of random steps and linear chirps, per joint."""
    out = np.zeros((steps, n, 12))
    for i in range(n):
        for j in range(12):
            t0 = 0
            while t0 < steps:
                length = int(rng.uniform(*p.piece_s) / dt)
                t = np.arange(min(length, steps - t0)) * dt
                if rng.random() < 0.5:
                    piece = np.full(len(t), rng.uniform(-p.step_amplitude, p.step_amplitude))
                else:
                    f0, f1 = np.sort(rng.uniform(*p.chirp_hz, size=2))
                    rate = (f1 - f0) / max(length * dt, dt)
                    phase = 2 * np.pi * (f0 * t + 0.5 * rate * t**2) + rng.uniform(0, 2 * np.pi)
                    piece = p.chirp_amplitude * np.sin(phase)
                out[t0 : t0 + len(t), i, j] = piece
                t0 += len(t)
    return out


class _Recorder:
    """Per-environment lists of rows, cut into segments at resets."""

    def __init__(self, n: int) -> None:
        self.open: list[dict[str, list]] = [self._empty() for _ in range(n)]
        self.done: list[DriveSegment] = []

    @staticmethod
    def _empty() -> dict[str, list]:
        return {s: [] for s in SIGNALS}

    def add(self, target, q, qd, torque) -> None:
        for i, rows in enumerate(self.open):
            for name, value in zip(SIGNALS, (target, q, qd, torque), strict=True):
                rows[name].append(value[i].copy())

    def cut(self, env_ids) -> None:
        for i in env_ids:
            rows = self.open[i]
            if rows["torque"]:
                self.done.append(DriveSegment(**{s: np.array(v) for s, v in rows.items()}))
            self.open[i] = self._empty()


def collect(
    cfg: EnvConfig, p: CollectParams, seed: int, trot: TrotParams, progress: bool = False
) -> list[DriveSegment]:
    """Run the scenarios on the configured actuator and return the drive data, by segment."""
    n, dt = p.num_envs, cfg.control_dt
    rng = np.random.default_rng(seed)
    env = BatchedANYmalEnv(cfg, n)
    rec = _Recorder(n)
    nominal = np.tile(cfg.robot.nominal_q, (n, 1))
    controller = TrotController.for_env(cfg, n, trot)
    command_slice = obs_slices()["command"]
    low, high = cfg.command_low, cfg.command_high

    every = max(1, int(p.command_s / dt))

    def trot_policy(t: int, obs: np.ndarray) -> np.ndarray:
        if t % every == 0:
            env.set_command(rng.uniform(low, high, size=(n, 3)))
        obs = obs.copy()
        obs[:, command_slice] = env.command
        return controller.act(obs)

    def run(steps: int, policy: Callable[[int, np.ndarray], np.ndarray], obs, bar, task) -> None:
        for t in range(steps):
            q, qd = env.state.q.copy(), env.state.qd.copy()
            obs, _, terminated, truncated, info = env.step(policy(t, obs))
            rec.add(info["joint_target"], q, qd, info["torque"])
            done = np.flatnonzero(terminated | truncated)
            if len(done):
                rec.cut(done)
                controller.reset(done)
            bar.advance(task)
        rec.cut(range(n))

    plan = [
        ("hang", int(p.hang_s / dt)),
        ("stand", int(p.stand_s / dt)),
        ("trot", int(p.trot_s / dt)),
    ]
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task("collect drive data", total=sum(s for _, s in plan))
        for k, (name, steps) in enumerate(plan):
            if steps == 0:
                continue
            obs, _ = env.reset(seed=seed + k)
            if name == "trot":
                controller.reset(np.arange(n))
                run(steps, trot_policy, obs, bar, task)
                continue
            if name == "hang":
                env.hang(np.arange(n), p.hang_height)
            scale = 1.0 if name == "hang" else p.stand_scale
            wiggle = scale * excitation(rng, steps, n, dt, p)
            run(steps, lambda t, obs, w=wiggle: nominal + w[t], obs, bar, task)
    env.close()
    return rec.done
