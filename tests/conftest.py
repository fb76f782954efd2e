"""Shared fixtures: composed configs and small environments on the real simulator."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import pytest
from omegaconf import OmegaConf

from gcpo_cli.env.batched import BatchedANYmalEnv
from gcpo_cli.env.factory import env_config
from gcpo_cli.hydra_configs import compose


@pytest.fixture(scope="session")
def default_cfg():
    return env_config(compose("env_info"))


def configured(cls, stage: str, key: str, overrides: Sequence[str] = (), **changes):
    """``cls`` built from the composed config's ``key``, with a test's own ``changes``: the YAML
    is the one source of defaults, so a test starts from the values the CLI uses."""
    group = OmegaConf.select(compose(stage, list(overrides)), key)
    return dataclasses.replace(cls(**OmegaConf.to_container(group, resolve=True)), **changes)


def trot_params(option: str = "trot", **changes):
    """The trot controller's parameters of ``conf/controller/<option>.yaml``."""
    from gcpo_cli.control.trot import TrotParams

    overrides = [f"controller={option}"]
    return configured(TrotParams, "gen_reference", "controller", overrides, **changes)


def actuator_config(option: str, **changes) -> dict:
    """``conf/actuator/<option>.yaml`` as the environment gets it, with ``changes``."""
    group = compose("env_info", [f"actuator={option}"]).actuator
    return {**OmegaConf.to_container(group, resolve=True), **changes}


def sea_params(**changes):
    """The analytic drive of ``conf/actuator/sea.yaml``."""
    from gcpo_cli.actuator.analytic import SeaParams

    return dataclasses.replace(SeaParams.from_config(actuator_config("sea")), **changes)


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
    trot = TrotController(env.cfg.robot, 1, env.cfg.control_dt, env.cfg.kp, trot_params())
    return env, trot, obs


def default_sigint() -> None:
    """``preexec_fn`` of a child that must see Ctrl-C: a shell's background job (``nohup … &``)
    starts with SIGINT ignored, its children inherit that, and Python then never raises
    KeyboardInterrupt (the interrupt tests ran to completion in such a job)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)
