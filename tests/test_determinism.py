"""Same seed, same rollout, however the instances are spread over processes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import gcpo_cli
from gcpo_cli.env.factory import env_config


def _rollout(num_envs: int, workers: int, seed: int, steps: int = 120) -> np.ndarray:
    env = gym.make_vec(
        gcpo_cli.ENV_ID,
        num_envs=num_envs,
        workers=workers,
        overrides=["randomization=paper", "task.max_episode_steps=50"],
    )
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    nominal = env_config().robot.nominal_q
    out = [obs]
    for _ in range(steps):
        action = nominal + 0.05 * rng.standard_normal((num_envs, 12))
        obs, reward, *_ = env.step(action)
        out.append(obs)
        out.append(reward[:, None].repeat(109, axis=1))
    env.close()
    return np.stack(out)


def test_same_seed_same_rollout():
    a, b = _rollout(2, 1, seed=5), _rollout(2, 1, seed=5)
    np.testing.assert_array_equal(a, b)
    c = _rollout(2, 1, seed=6)
    assert np.abs(a - c).max() > 1e-3


def test_worker_processes_give_the_same_rollout():
    np.testing.assert_array_equal(_rollout(3, 1, seed=2), _rollout(3, 2, seed=2))
