"""Spread a batched environment over worker processes, one batch of simulators in each.

The parent sends each worker its slice of the actions and concatenates what comes back; every
worker runs a :class:`BatchedANYmalEnv` over its share of the instances, so the per-step work
inside a worker stays batched and the processes use every core.
"""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing.connection import Connection
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from gcpo_cli.env.batched import action_space, observation_space
from gcpo_cli.env.config import ETA_NAMES, KAPPA_NAMES


def _worker(conn: Connection, plain_cfg: dict, num_envs: int, offset: int, total: int) -> None:
    import os

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from gcpo_cli.env.batched import BatchedANYmalEnv
    from gcpo_cli.env.config import EnvConfig

    env = BatchedANYmalEnv(
        EnvConfig.from_config(plain_cfg), num_envs, env_offset=offset, total_envs=total
    )
    try:
        while True:
            command, payload = conn.recv()
            if command == "step":
                conn.send(env.step(payload))
            elif command == "reset":
                conn.send(env.reset(seed=payload))
            elif command == "curriculum":
                env.set_curriculum(*payload)
                conn.send(None)
            elif command == "close":
                break
    except KeyboardInterrupt:
        pass
    finally:
        env.close()
        conn.close()


def _merge(parts: list[Any]) -> Any:
    """Concatenate per-worker results along the batch axis, recursing into dicts."""
    first = parts[0]
    if isinstance(first, dict):
        keys = set().union(*(p.keys() for p in parts))
        return {
            k: _merge([p[k] for p in parts])
            if all(k in p for p in parts)
            else _merge_partial(parts, k)
            for k in keys
        }
    return np.concatenate(parts, axis=0)


def _merge_partial(parts: list[dict], key: str) -> np.ndarray:
    """A key only some workers returned (final_obs and its mask): the rest fill with zeros."""
    ref = next(p[key] for p in parts if key in p)
    chunks = []
    for p in parts:
        n = len(p["costs"])
        chunks.append(p[key] if key in p else np.zeros((n, *ref.shape[1:]), ref.dtype))
    return np.concatenate(chunks, axis=0)


class ProcessVectorEnv(VectorEnv):
    """``num_envs`` instances over ``workers`` processes, with the batched env's API."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}
    cost_names = KAPPA_NAMES
    eta_names = ETA_NAMES

    def __init__(self, plain_cfg: dict, num_envs: int, workers: int) -> None:
        from gcpo_cli.env.config import EnvConfig

        cfg = EnvConfig.from_config(plain_cfg)
        self.num_envs = num_envs
        self.single_observation_space = observation_space()
        self.single_action_space = action_space(cfg)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        sizes = [num_envs // workers + (1 if w < num_envs % workers else 0) for w in range(workers)]
        self._bounds = np.cumsum([0, *sizes])
        ctx = mp.get_context("spawn")
        self._conns, self._procs = [], []
        for w in range(workers):
            parent, child = ctx.Pipe()
            proc = ctx.Process(
                target=_worker,
                daemon=True,
                args=(child, plain_cfg, sizes[w], int(self._bounds[w]), num_envs),
            )
            proc.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(proc)

    def _call(self, command: str, payloads: list) -> list:
        for conn, payload in zip(self._conns, payloads, strict=True):
            conn.send((command, payload))
        results = []
        for w, conn in enumerate(self._conns):
            try:
                results.append(conn.recv())
            except (EOFError, ConnectionError) as exc:
                code = self._procs[w].exitcode
                raise RuntimeError(
                    f"environment worker {w} died during '{command}' (exit code {code})"
                ) from exc
        return results

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        results = self._call("reset", [seed] * len(self._conns))
        return np.concatenate([obs for obs, _ in results]), {}

    def step(self, actions: np.ndarray):
        actions = np.asarray(actions)
        chunks = [actions[a:b] for a, b in zip(self._bounds[:-1], self._bounds[1:], strict=True)]
        results = self._call("step", chunks)
        obs, rew, term, trunc = (np.concatenate([r[k] for r in results]) for k in range(4))
        return obs, rew, term, trunc, _merge([r[4] for r in results])

    def set_curriculum(self, noise_scale: float | None = None, reward_scale: float | None = None):
        self._call("curriculum", [(noise_scale, reward_scale)] * len(self._conns))

    def close_extras(self, **kwargs: Any) -> None:
        for conn in self._conns:
            try:
                conn.send(("close", None))
            except (BrokenPipeError, OSError):
                continue
        for proc in self._procs:
            proc.join(timeout=5)
            if proc.is_alive():
                proc.terminate()
