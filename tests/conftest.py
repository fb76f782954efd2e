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
