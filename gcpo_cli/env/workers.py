"""Spread a batched environment over worker processes, one batch of simulators in each.

Every worker runs a :class:`BatchedANYmalEnv` over its share of the instances, so the per-step
work inside a worker stays batched and the processes use every core. Actions and results travel
through one shared-memory table (a row per instance), so a step costs each worker a few bytes
on its pipe instead of pickling arrays; only termination causes (strings) go through the pipe.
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
from gcpo_cli.env.config import ETA_NAMES, KAPPA_NAMES, EnvConfig
from gcpo_cli.env.layout import ACTION_DIM, OBS_DIM
from gcpo_cli.errors import RunFailure

_LIVENESS_S = 1.0  # while waiting on a worker, check this often that it is still alive


class WorkerError(RunFailure):
    """A worker process died or its simulator raised: the step it was part of is lost."""


# Columns of the shared result table, in order; "terms" has one column per reward term.
_FIXED = [
    ("obs", OBS_DIM),
    ("reward", 1),
    ("terminated", 1),
    ("truncated", 1),
    ("costs", len(KAPPA_NAMES)),
    ("eta", len(ETA_NAMES)),
    ("final_obs", OBS_DIM),
    ("_final_obs", 1),
    ("torque", ACTION_DIM),
    ("joint_target", ACTION_DIM),
    ("base_twist", 3),
    ("command", 3),
    ("contacts", 4),
    ("joint_position", ACTION_DIM),
    ("joint_velocity", ACTION_DIM),
    ("joint_acceleration", ACTION_DIM),
]


def _columns(term_names: list[str]) -> dict[str, slice]:
    out, start = {}, 0
    for name, size in [*_FIXED, ("terms", len(term_names))]:
        out[name] = slice(start, start + size)
        start += size
    return out


def reward_term_names(cfg: EnvConfig) -> list[str]:
    """The keys of ``info['reward_terms']`` for this config, in a fixed order."""
    from gcpo_cli.env.config import REWARD_NAMES, RHO_NAMES

    names = list(REWARD_NAMES)
    if cfg.constraints.rho_enabled:
        names += [f"rho_{n}" for n in RHO_NAMES]
    if cfg.constraints.recovery_enabled:
        names.append("recovery")
    return names


class _Shard:
    """One batch of instances writing its results into its rows of the shared table."""

    def __init__(
        self, cfg: EnvConfig, rows: slice, total: int, actions: np.ndarray, table: np.ndarray
    ) -> None:
        from gcpo_cli.env.batched import BatchedANYmalEnv

        self.names = reward_term_names(cfg)
        self.cols = _columns(self.names)
        self.actions, self.table = actions[rows], table[rows]
        self.env = BatchedANYmalEnv(
            cfg, rows.stop - rows.start, env_offset=rows.start, total_envs=total
        )

    def step(self) -> dict[int, str]:
        """Step, write the results, and return the termination causes by row."""
        t, c = self.table, self.cols
        obs, reward, term, trunc, info = self.env.step(self.actions)
        t[:, c["obs"]] = obs
        t[:, c["reward"]] = reward[:, None]
        t[:, c["terminated"]] = term[:, None]
        t[:, c["truncated"]] = trunc[:, None]
        t[:, c["costs"]] = info["costs"]
        t[:, c["eta"]] = info["eta"]
        t[:, c["torque"]] = info["torque"]
        t[:, c["joint_target"]] = info["joint_target"]
        t[:, c["contacts"]] = info["contacts"]
        for key in (
            "base_twist",
            "command",
            "joint_position",
            "joint_velocity",
            "joint_acceleration",
        ):
            t[:, c[key]] = info[key]
        t[:, c["terms"]] = np.stack([info["reward_terms"][n] for n in self.names], 1)
        done = info.get("_final_obs")
        t[:, c["_final_obs"]] = 0.0 if done is None else done[:, None]
        if done is not None:
            t[:, c["final_obs"]] = info["final_obs"]
        return {int(i): info["termination_cause"][i] for i in np.flatnonzero(term)}

    def reset(self, seed: int | None, command: np.ndarray | None, rows: slice) -> None:
        options = None if command is None else {"command": command[rows]}
        self.table[:, self.cols["obs"]], _ = self.env.reset(seed=seed, options=options)

    def push(self, env_ids: np.ndarray, force: np.ndarray, duration: np.ndarray, rows: slice):
        mine = (env_ids >= rows.start) & (env_ids < rows.stop)
        if mine.any():
            self.env.push(env_ids[mine] - rows.start, force[mine], duration[mine])

    def close(self) -> None:
        self.env.close()
        del self.actions, self.table


def _serve(shard: _Shard, command: str, payload: Any, rows: slice) -> Any:
    if command == "step":
        return shard.step()
    if command == "reset":
        return shard.reset(*payload, rows)
    if command == "curriculum":
        return shard.env.set_curriculum(*payload)
    if command == "command":
        return shard.env.set_command(payload[rows])
    if command == "push":
        return shard.push(*payload, rows)
    raise ValueError(f"unknown worker command '{command}'")


def _worker(conn: Connection, plain_cfg: dict, rows: slice, total: int, shm_names: tuple) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle (it saves)
    cfg = EnvConfig.from_config(plain_cfg)
    width = _columns(reward_term_names(cfg))["terms"].stop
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
                conn.send(("ok", _serve(shard, command, payload, rows)))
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

    def __init__(self, plain_cfg: dict, num_envs: int, workers: int) -> None:
        cfg = EnvConfig.from_config(plain_cfg)
        self.num_envs = num_envs
        self.single_observation_space = observation_space()
        self.single_action_space = action_space(cfg)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self._term_names = reward_term_names(cfg)
        self._cols = _columns(self._term_names)
        width = self._cols["terms"].stop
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
                target=_worker, daemon=True, args=(child, plain_cfg, rows, num_envs, shm_names)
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
        if command == "step":
            results = [self._local.step()]
        elif command == "reset":
            results = [self._local.reset(*payload, slice(0, self._local.env.num_envs))]
        elif command == "curriculum":
            results = [self._local.env.set_curriculum(*payload)]
        elif command == "command":
            results = [self._local.env.set_command(payload[: self._local.env.num_envs])]
        elif command == "push":
            results = [self._local.push(*payload, slice(0, self._local.env.num_envs))]
        else:
            results = []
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
            command = np.asarray(command, dtype=float).reshape(self.num_envs, 3)
        self._call("reset", (seed, command))
        return self._table[:, self._cols["obs"]].astype(np.float32), {}

    def step(self, actions: np.ndarray):
        self._actions[:] = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, ACTION_DIM)
        per_worker = self._call("step")
        t, c = self._table.copy(), self._cols
        causes = np.full(self.num_envs, "", dtype=object)
        for offset, found in zip(self._offsets, per_worker, strict=True):
            for i, cause in found.items():
                causes[offset + i] = cause
        info: dict[str, Any] = {
            "costs": t[:, c["costs"]],
            "reward_terms": {n: t[:, c["terms"].start + k] for k, n in enumerate(self._term_names)},
            "eta": t[:, c["eta"]].astype(bool),
            "termination_cause": causes,
            "torque": t[:, c["torque"]],
            "joint_target": t[:, c["joint_target"]],
            "base_twist": t[:, c["base_twist"]],
            "command": t[:, c["command"]],
            "contacts": t[:, c["contacts"]].astype(bool),
            "joint_position": t[:, c["joint_position"]],
            "joint_velocity": t[:, c["joint_velocity"]],
            "joint_acceleration": t[:, c["joint_acceleration"]],
        }
        done = t[:, c["_final_obs"].start].astype(bool)
        if done.any():
            info["final_obs"], info["_final_obs"] = t[:, c["final_obs"]].astype(np.float32), done
        return (
            t[:, c["obs"]].astype(np.float32),
            t[:, c["reward"].start].astype(np.float32),
            t[:, c["terminated"].start].astype(bool),
            t[:, c["truncated"].start].astype(bool),
            info,
        )

    def set_curriculum(self, noise_scale: float | None = None, reward_scale: float | None = None):
        self._call("curriculum", (noise_scale, reward_scale))

    def set_command(self, command: np.ndarray) -> None:
        self._call("command", np.asarray(command, dtype=float).reshape(self.num_envs, 3))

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
