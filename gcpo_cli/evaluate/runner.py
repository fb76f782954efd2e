"""Run a batch of evaluation episodes and keep every step's measurements.

One batch is one environment (one env-level perturbation: gravity, payload, weak drive,
control rate) with many instances; each instance runs one variant's delay and push. Instances
that fall respawn and go on with the current command, as a new episode.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gcpo_cli.env.delay import DelayLine
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.layout import obs_slices
from gcpo_cli.env.settings import ETA_NAMES, EnvConfig
from gcpo_cli.evaluate.scenario import Perturbation, Scenario, push_force

_Q = obs_slices()["joint_position"]
_CMD = obs_slices()["command"]
_FALL = ETA_NAMES.index("fall")


@dataclass
class EpisodeBatch:
    """Per-step arrays (T, N, ...) of one batch, and who ran what."""

    variant: np.ndarray  # (N,) index into the scenario's variants
    replica: np.ndarray  # (N,) episode slot within the variant
    steps: dict[str, np.ndarray]
    dt: float


def run_batch(
    scenario: Scenario,
    variants: list[Perturbation],
    variant_ids: np.ndarray,
    replicas: np.ndarray,
    plain: dict,
    make_agent: Callable[[int, EnvConfig], object],
    decimation: int,
    dt: float,
    workers: int,
    seed: int,
    advance: Callable[[int], None] = lambda n: None,
) -> EpisodeBatch:
    n = len(variant_ids)
    # the scenario sets the commands: a task that resamples them mid-episode would replace them
    task = {**plain["task"], "max_episode_steps": scenario.steps + 1, "resample_s": None}
    env_cfg = env_config({**plain, "task": task})
    env = make_vector_env(n, env_cfg, workers=min(workers, n))
    agent = make_agent(n, env_cfg)
    rng = np.random.default_rng(seed)
    mine = [variants[v] for v in variant_ids]
    delay = DelayLine(np.array([p.delay_ms for p in mine]), dt, rng)
    pushed = np.array([p.push_n > 0 and p.push_s > 0 for p in mine])
    forces = np.stack([push_force(p) for p in mine])
    push_steps = np.array([int(round(p.push_s * scenario.time_scale / dt)) for p in mine])
    push_left = np.zeros(n, dtype=int)
    episode = np.arange(n)
    next_episode = n
    since_spawn = np.zeros(n, dtype=int)
    rows: dict[str, list] = {}

    def record(**values: np.ndarray) -> None:
        for key, value in values.items():
            rows.setdefault(key, []).append(np.array(value))

    try:
        obs = None
        held = None
        t_global = 0
        for k, seg in enumerate(scenario.segments):
            command = np.tile(seg.command, (n, 1))
            if obs is None:
                obs, _ = env.reset(seed=seed, options={"command": command})
                delay.reset(np.arange(n), obs[:, _Q])
            else:
                env.set_command(command)
                obs[:, _CMD] = command
            for t in range(seg.steps):
                if t_global % decimation == 0 or held is None:
                    held = np.asarray(agent.act(obs), dtype=float)
                applied, lag = delay(held)
                if t_global == scenario.push_at_steps and pushed.any():
                    ids = np.flatnonzero(pushed)
                    env.push(ids, forces[ids], push_steps[ids] * dt)
                    push_left[ids] = push_steps[ids]
                obs, _, terminated, truncated, info = env.step(applied)
                fell = terminated & info["eta"][:, _FALL]
                record(
                    segment=np.full(n, k),
                    t=np.full(n, t),
                    episode=episode.copy(),
                    since_spawn=since_spawn.copy(),
                    command=command,
                    twist=info["base_twist"],
                    q=info["joint_position"],
                    qd=info["joint_velocity"],
                    qdd=info["joint_acceleration"],
                    torque=info["torque"],
                    contacts=info["contacts"],
                    costs=info["costs"],
                    delay_steps=lag,
                    pushing=push_left > 0,
                    fell=fell,
                )
                push_left = np.maximum(push_left - 1, 0)
                since_spawn += 1
                done = terminated | truncated
                if done.any():
                    ids = np.flatnonzero(done)
                    agent.reset(ids)
                    delay.reset(ids, obs[ids][:, _Q])
                    env.set_command(command)
                    obs[ids, _CMD] = seg.command
                    push_left[ids] = 0  # a respawn ends the push (the simulator drops it)
                    since_spawn[ids] = 0
                    episode[ids] = np.arange(next_episode, next_episode + len(ids))
                    next_episode += len(ids)
                t_global += 1
                advance(n)
    finally:
        env.close()
    steps = {key: np.stack(values) for key, values in rows.items()}
    return EpisodeBatch(np.asarray(variant_ids), np.asarray(replicas), steps, dt)
