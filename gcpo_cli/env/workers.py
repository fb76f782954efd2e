"""Spread a batched environment over worker processes, one batch of simulators in each.

Every worker runs a :class:`BatchedANYmalEnv` over its share of the instances, so the per-step
work inside a worker stays batched and the processes use every core. Actions and results travel
through one shared-memory table (a row per instance, its columns laid out from the step schema
of :mod:`gcpo_cli.env.protocol`), so a step costs each worker a few bytes on its pipe instead of
pickling arrays; only the text fields (termination causes) go through the pipe.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
from multiprocessing.connection import Connection
from multiprocessing.shared_memory import SharedMemory
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from gcpo_cli.env.batched import action_space, observation_space
from gcpo_cli.env.layout import ACTION_DIM, COMMAND_DIM
from gcpo_cli.env.protocol import FINAL, INFO, STEP, Field, reward_term_names
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES, EnvConfig
from gcpo_cli.errors import RunFailure

_LIVENESS_S = 1.0  # while waiting on a worker, check this often that it is still alive


class WorkerError(RunFailure):
    """A worker process died or its simulator raised: the step it was part of is lost."""


_TABLE = tuple(f for f in (*STEP, *FINAL, *INFO) if f.dtype is not object)  # numbers
_TEXT = tuple(f for f in INFO if f.dtype is object)  # strings: by pipe, the non-empty ones


def _columns(term_names: list[str]) -> tuple[dict[str, slice], int]:
    """Where each numeric field sits in a row of the shared table (a column per reward term),
    and the row's width."""
    out, start = {}, 0
    for f in _TABLE:
        size = len(term_names) if f.dtype is dict else f.width
        out[f.name] = slice(start, start + size)
        start += size
    return out, start


class _Shard:
    """One batch of instances writing its results into its rows of the shared table."""

    def __init__(
        self, cfg: EnvConfig, rows: slice, total: int, actions: np.ndarray, table: np.ndarray
    ) -> None:
        from gcpo_cli.env.batched import BatchedANYmalEnv

        self.rows = rows
        self.names = reward_term_names(cfg)
        self.cols, _ = _columns(self.names)
        self.actions, self.table = actions[rows], table[rows]
        self.env = BatchedANYmalEnv(
            cfg, rows.stop - rows.start, env_offset=rows.start, total_envs=total
        )

    def step(self) -> dict[str, dict[int, str]]:
        """Step, write the numbers into the table, and return the text fields' non-empty
        entries by row."""
        obs, reward, terminated, truncated, info = self.env.step(self.actions)
        n = len(self.table)
        returned = zip([f.name for f in STEP], (obs, reward, terminated, truncated), strict=True)
        # no episode ended: final_obs is obs, as in the batched env's own rows that go on
        values = {"final_obs": obs, "_final_obs": np.zeros(n, bool), **info, **dict(returned)}
        for f in _TABLE:
            value = values[f.name]
            if f.dtype is dict:
                value = np.stack([value[name] for name in self.names], 1)
            self.table[:, self.cols[f.name]] = value.reshape(n, -1)
        return {
            f.name: {int(i): values[f.name][i] for i in np.flatnonzero(values[f.name] != "")}
            for f in _TEXT
        }

    def reset(self, seed: int | None, command: np.ndarray | None) -> None:
        options = None if command is None else {"command": command[self.rows]}
        self.table[:, self.cols["obs"]], _ = self.env.reset(seed=seed, options=options)

    def push(self, env_ids: np.ndarray, force: np.ndarray, duration: np.ndarray) -> None:
        start, stop = self.rows.start, self.rows.stop
        mine = (env_ids >= start) & (env_ids < stop)
        if mine.any():
            self.env.push(env_ids[mine] - start, force[mine], duration[mine])

    def close(self) -> None:
        self.env.close()
        del self.actions, self.table


def _serve(shard: _Shard, command: str, payload: Any) -> Any:
    """One command on one shard: a worker's and the parent's own share alike."""
    if command == "step":
        return shard.step()
    if command == "reset":
        return shard.reset(*payload)
    if command == "curriculum":
        return shard.env.set_curriculum(*payload)
    if command == "command":
        return shard.env.set_command(payload[shard.rows])
    if command == "push":
        return shard.push(*payload)
    raise ValueError(f"unknown worker command '{command}'")


def _worker(conn: Connection, cfg: EnvConfig, rows: slice, total: int, shm_names: tuple) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle (it saves)
    _, width = _columns(reward_term_names(cfg))
    act_shm, res_shm = SharedMemory(shm_names[0]), SharedMemory(shm_names[1])
    shard = _Shard(
        cfg,
        rows,
        total,
        np.ndarray((total, ACTION_DIM), np.float64, act_shm.buf),
        np.ndarray((total, width), np.float64, res_shm.buf),
    )
    try:
        while True:
            command, payload = conn.recv()
            if command == "close":
                break
            try:
                conn.send(("ok", _serve(shard, command, payload)))
            except Exception as exc:  # the simulator raised: report it, then stop this worker
                conn.send(("error", f"{type(exc).__name__}: {exc}"))
                break
    except (KeyboardInterrupt, EOFError):  # Ctrl-C, or the parent went away
        pass
    finally:
        shard.close()
        act_shm.close()
        res_shm.close()
        conn.close()


class ProcessVectorEnv(VectorEnv):
    """``num_envs`` instances over ``workers`` processes, with the batched env's API.

    The first share of instances is stepped in this process while the other ``workers - 1``
    step theirs, so no core waits on a process that only gathers results.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}
    cost_names = KAPPA_NAMES
    eta_names = ETA_NAMES

    def __init__(self, cfg: EnvConfig, num_envs: int, workers: int) -> None:
        """``cfg`` goes to each worker pickled: parsed and checked once, by the caller."""
        self.num_envs = num_envs
        self.single_observation_space = observation_space()
        self.single_action_space = action_space(cfg)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self._term_names = reward_term_names(cfg)
        self._cols, width = _columns(self._term_names)
        self._act_shm = SharedMemory(create=True, size=num_envs * ACTION_DIM * 8)
        self._res_shm = SharedMemory(create=True, size=num_envs * width * 8)
        self._actions = np.ndarray((num_envs, ACTION_DIM), np.float64, self._act_shm.buf)
        self._table = np.ndarray((num_envs, width), np.float64, self._res_shm.buf)
        sizes = [num_envs // workers + (1 if w < num_envs % workers else 0) for w in range(workers)]
        bounds = np.cumsum([0, *sizes])
        self._offsets = bounds[:-1]
        ctx = mp.get_context("spawn")
        self._conns, self._procs = [], []
        shm_names = (self._act_shm.name, self._res_shm.name)
        for w in range(1, workers):
            parent, child = ctx.Pipe()
            rows = slice(int(bounds[w]), int(bounds[w + 1]))
            proc = ctx.Process(
                target=_worker, daemon=True, args=(child, cfg, rows, num_envs, shm_names)
            )
            proc.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(proc)
        self._local = _Shard(cfg, slice(0, int(bounds[1])), num_envs, self._actions, self._table)

    def _call(self, command: str, payload: Any = None) -> list:
        """Send a command to the workers, run it on the local shard, gather the replies."""
        for w, conn in enumerate(self._conns):
            try:
                conn.send((command, payload))
            except (BrokenPipeError, ConnectionError, OSError):  # died since the last reply
                self._died(w, command)
        results = [_serve(self._local, command, payload)]
        for w, conn in enumerate(self._conns):
            results.append(self._receive(w, conn, command))
        return results

    def _receive(self, w: int, conn: Connection, command: str) -> Any:
        """Worker ``w``'s reply; a dead or failing worker raises instead of hanging the run."""
        proc = self._procs[w]
        try:
            while not conn.poll(_LIVENESS_S):
                if not proc.is_alive():
                    raise EOFError
            status, value = conn.recv()
        except (EOFError, ConnectionError):
            self._died(w, command)
        if status == "error":
            raise WorkerError(
                f"environment worker {w + 1} (pid {proc.pid}) failed during '{command}': "
                f"{value}; this batch is discarded"
            )
        return value

    def _died(self, w: int, command: str) -> None:
        proc = self._procs[w]
        proc.join(timeout=1)
        raise WorkerError(
            f"environment worker {w + 1} (pid {proc.pid}) died during '{command}' "
            f"(exit code {proc.exitcode}); this batch is discarded"
        ) from None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        command = None if not options else options.get("command")
        if command is not None:
            command = np.asarray(command, dtype=float).reshape(self.num_envs, COMMAND_DIM)
        self._call("reset", (seed, command))
        return self._table[:, self._cols["obs"]].astype(np.float32), {}

    def step(self, actions: np.ndarray):
        self._actions[:] = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, ACTION_DIM)
        per_worker = self._call("step")
        t = self._table.copy()
        values = {f.name: self._read(t, f) for f in _TABLE}
        for f in _TEXT:
            values[f.name] = np.full(self.num_envs, "", dtype=object)
            for offset, found in zip(self._offsets, per_worker, strict=True):
                for i, text in found[f.name].items():
                    values[f.name][offset + i] = text
        info: dict[str, Any] = {f.name: values[f.name] for f in INFO}
        if values["_final_obs"].any():
            info.update({f.name: values[f.name] for f in FINAL})
        return (*(values[f.name] for f in STEP), info)

    def _read(self, t: np.ndarray, f: Field) -> Any:
        """Field ``f`` of every instance from (a copy of) the shared table."""
        cols = self._cols[f.name]
        if f.dtype is dict:
            return {name: t[:, cols.start + k] for k, name in enumerate(self._term_names)}
        return t[:, cols].reshape(self.num_envs, *f.shape).astype(f.dtype, copy=False)

    def set_curriculum(self, noise_scale: float | None = None, reward_scale: float | None = None):
        self._call("curriculum", (noise_scale, reward_scale))

    def set_command(self, command: np.ndarray) -> None:
        self._call("command", np.asarray(command, dtype=float).reshape(self.num_envs, COMMAND_DIM))

    def push(self, env_ids: np.ndarray, force: np.ndarray, duration: np.ndarray) -> None:
        """Push the listed bases (global indices) with world forces (k, 3) N for (k,) s."""
        ids = np.asarray(env_ids, dtype=int)
        self._call("push", (ids, np.asarray(force, float), np.asarray(duration, float)))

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
        self._local.close()
        del self._actions, self._table
        for shm in (self._act_shm, self._res_shm):
            shm.close()
            shm.unlink()
