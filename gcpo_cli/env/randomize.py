"""Per-episode draws of the paper's domain randomisation, and the per-step noise."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcpo_cli.env.layout import ACTION_DIM, OBS_DIM
from gcpo_cli.env.settings import EnvConfig
from gcpo_cli.robot.description import RobotDescription
from gcpo_cli.robot.names import N_LINKS


@dataclass
class EpisodeDraw:
    """What one environment instance runs with for one episode."""

    robot: RobotDescription
    gravity: float  # m/s^2
    torque_scale: float  # s_t
    k_damp: float  # complementary-filter gain on the policy output
    control_dt: float  # s
    command: np.ndarray  # (3,) forward, lateral, yaw rate
    q0: np.ndarray  # (12,) initial joint positions

    def scalars(self) -> dict[str, float]:
        """The draw's scalar parameters, for reports of which robots fell."""
        return {
            "torque_scale": self.torque_scale,
            "gravity": self.gravity,
            "mass": self.robot.total_mass,
            "k_damp": self.k_damp,
            "control_dt": self.control_dt,
        }


def _uniform(rng: np.random.Generator, bounds: tuple[float, float] | None, default: float) -> float:
    return default if bounds is None else float(rng.uniform(*bounds))


def draw_episode(cfg: EnvConfig, rng: np.random.Generator, noise_scale: float) -> EpisodeDraw:
    """Sample one episode's parameters. Draw order is fixed so a seed gives the same episode."""
    r = cfg.randomization
    robot = cfg.robot
    if r.link_mass is not None or r.link_size is not None:
        mass = rng.uniform(*r.link_mass, N_LINKS) if r.link_mass else np.ones(N_LINKS)
        size = rng.uniform(*r.link_size, N_LINKS) if r.link_size else np.ones(N_LINKS)
        robot = robot.scaled(mass, size)
    gravity = cfg.gravity * _uniform(rng, r.gravity, 1.0)
    torque_scale = _uniform(rng, r.torque_scale, 1.0)
    k_damp = _uniform(rng, (1.0 - noise_scale / 4.0, 1.0) if r.actuator_damping else None, 1.0)
    control_dt = _uniform(rng, r.control_dt, cfg.control_dt)
    command = draw_command(cfg, rng)
    noise = cfg.initial_joint_noise
    q0 = robot.nominal_q + rng.uniform(-noise, noise, ACTION_DIM)
    return EpisodeDraw(robot, gravity, torque_scale, k_damp, control_dt, command, q0)


def draw_command(cfg: EnvConfig, rng: np.random.Generator) -> np.ndarray:
    """(3,) a command from the task's ranges: forward, lateral, yaw rate. With
    ``command_one_axis`` one axis with a range is drawn, the others are 0: the commands the
    evaluation's tracking scenario gives and the reference data holds, not their combinations."""
    if not cfg.command_one_axis:
        return rng.uniform(cfg.command_low, cfg.command_high)
    command = np.zeros(3)
    axes = np.flatnonzero(cfg.command_high > cfg.command_low)
    if len(axes):
        k = axes[rng.integers(len(axes))]
        command[k] = rng.uniform(cfg.command_low[k], cfg.command_high[k])
    return command


class StepNoise:
    """Observation (N, 109) and action (N, 12) noise, drawn ahead in blocks of steps.

    Each instance draws from its own stream, so its noise does not depend on how many
    instances share its process; drawing 64 steps at a time keeps the per-step cost to one
    array slice instead of one generator call per instance.
    """

    BLOCK = 64

    def __init__(self, cfg: EnvConfig, streams: list[np.random.SeedSequence]) -> None:
        r = cfg.randomization
        self._obs_std, self._act_std = r.obs_std, r.action_std
        self._rngs = [np.random.default_rng(s) for s in streams]
        self._block = np.empty((len(streams), self.BLOCK, OBS_DIM + ACTION_DIM))
        self._cursor = self.BLOCK

    def draw(self, noise_scale: float) -> tuple[np.ndarray | None, np.ndarray | None]:
        if noise_scale <= 0 or (self._obs_std is None and self._act_std is None):
            return None, None
        if self._cursor == self.BLOCK:
            for i, g in enumerate(self._rngs):
                self._block[i] = g.standard_normal((self.BLOCK, OBS_DIM + ACTION_DIM))
            self._cursor = 0
        z = self._block[:, self._cursor]
        self._cursor += 1
        obs = None if self._obs_std is None else z[:, :OBS_DIM] * (self._obs_std * noise_scale)
        act = None if self._act_std is None else z[:, OBS_DIM:] * (self._act_std * noise_scale)
        return obs, act
