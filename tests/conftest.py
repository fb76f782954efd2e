"""Shared fixtures: composed configs and small environments on the real simulator."""

from __future__ import annotations

import numpy as np
import pytest

from gcpo_cli.config import compose
from gcpo_cli.env.batched import BatchedANYmalEnv
from gcpo_cli.env.factory import env_config


@pytest.fixture(scope="session")
def default_cfg():
    return env_config(compose("env_info"))


def make_batch(n: int = 1, overrides: tuple[str, ...] = (), **kwargs) -> BatchedANYmalEnv:
    return BatchedANYmalEnv(env_config(compose("env_info", list(overrides))), n, **kwargs)


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def trot_batch(forward: float) -> tuple[BatchedANYmalEnv, object, np.ndarray]:
    """One environment commanded ``forward`` m/s straight ahead, its trot controller, first obs."""
    from gcpo_cli.control.trot import TrotController

    command = (
        f"task.command.forward=[{forward},{forward}]",
        "task.command.lateral=[0,0]",
        "task.command.yaw_rate=[0,0]",
        "task.max_episode_steps=5000",
    )
    env = make_batch(1, command, autoreset=False)
    obs, _ = env.reset(seed=0)
    return env, TrotController(env.cfg.robot, 1, env.cfg.control_dt, env.cfg.kp), obs


def default_sigint() -> None:
    """``preexec_fn`` of a child that must see Ctrl-C: a shell's background job (``nohup … &``)
    starts with SIGINT ignored, its children inherit that, and Python then never raises
    KeyboardInterrupt (the interrupt tests ran to completion in such a job)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)
