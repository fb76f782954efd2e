"""The environment as a whole: gymnasium API, stepping semantics, terminations, standing."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gcpo_cli
from gcpo_cli.env.settings import KAPPA_NAMES
from tests.conftest import make_batch


def test_gymnasium_make_passes_env_checker():
    env = gym.make(gcpo_cli.ENV_ID)
    with pytest.warns(UserWarning):  # gymnasium's advice on unbounded/unnormalised boxes
        check_env(env.unwrapped)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (109,) and obs.dtype == np.float32
    _, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert info["costs"].shape == (len(KAPPA_NAMES),)
    assert env.unwrapped.cost_names == KAPPA_NAMES
    assert isinstance(reward, float) and isinstance(info["termination_cause"], str)
    env.close()


def test_make_vec_is_natively_batched():
    env = gym.make_vec(gcpo_cli.ENV_ID, num_envs=3)
    from gcpo_cli.env.batched import BatchedANYmalEnv

    assert isinstance(env, BatchedANYmalEnv)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 109)
    obs, reward, term, trunc, info = env.step(env.action_space.sample())
    assert reward.shape == (3,) and info["costs"].shape == (3, 5) and info["eta"].shape == (3, 6)
    env.close()


def test_reward_is_the_sum_of_its_terms():
    env = make_batch(2, ("randomization=paper",))
    env.reset(seed=1)
    for _ in range(60):
        _, reward, _, _, info = env.step(env.action_space.sample())
        total = sum(info["reward_terms"].values())
        np.testing.assert_allclose(reward, total, rtol=1e-5, atol=1e-6)
    env.close()


def test_eta_violation_terminates_and_names_the_cause():
    # a tiny no-go foot region: the sag under the PD hold leaves it as soon as eta is checked
    env = make_batch(
        1, ("constraints.eta.foot_region.half_extents=[0.01,0.01,0.01]",), autoreset=False
    )
    env.reset(seed=0)
    grace = env.cfg.constraints.eta_grace_steps
    ended_at = None
    for step in range(1, grace + 5):
        _, _, terminated, truncated, info = env.step(env.cfg.robot.nominal_q[None])
        if terminated[0]:
            ended_at = step
            break
    assert ended_at == grace + 1 and not truncated[0]  # the first step that eta is checked
    assert "foot_region" in info["termination_cause"][0]
    env.close()


def test_time_limit_truncates_and_autoreset_returns_final_obs():
    env = make_batch(2, ("task.max_episode_steps=5",))
    env.reset(seed=0)
    a = np.tile(env.cfg.robot.nominal_q, (2, 1))
    for _ in range(4):
        *_, trunc, info = env.step(a)
        assert not trunc.any()
    obs, _, term, trunc, info = env.step(a)
    assert trunc.all() and not term.any()
    assert info["_final_obs"].all() and info["final_obs"].shape == (2, 109)
    assert (env.steps == 0).all()  # reset in the same step
    env.close()


def test_robot_stands_under_pd_hold_for_five_seconds():
    env = make_batch(1, ("task.max_episode_steps=3000",), autoreset=False)
    env.reset(seed=0)
    q0 = env.cfg.robot.nominal_q[None]
    steps = int(5.0 / env.cfg.control_dt)
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(q0)
        assert not terminated[0] and not truncated[0]
    assert obs[0, 0] > 0.3  # base height: crouched by the PD sag, not fallen
    assert np.abs(obs[0, 1:3]).max() < 0.05  # roll, pitch
    assert np.abs(obs[0, 4:7]).max() < 0.02  # at rest
    assert env.state.foot_force[0].min() > 30.0  # every foot carries load
    env.close()


def test_external_push_moves_the_base():
    env = make_batch(1, autoreset=False)
    env.reset(seed=0)
    q0 = env.cfg.robot.nominal_q[None]
    for _ in range(100):
        env.step(q0)
    env.sim.apply_base_force(np.array([0]), np.array([[0.0, 150.0, 0.0]]), np.array([0.1]))
    for _ in range(60):
        obs, *_ = env.step(q0)
    assert env.state.base_lin_vel[0, 1] > 0.05 or env.state.base_pos[0, 1] > 0.01
    assert env.sim._push_left[0] <= 0.0
    env.close()


def test_commands_are_redrawn_every_resample_interval_within_an_episode():
    env = make_batch(2, ("task.resample_s=0.01", "task.max_episode_steps=1000"))  # 4 steps
    obs, _ = env.reset(seed=0)
    seen = [obs[:, -3:].copy()]
    answered = []
    for _ in range(8):
        obs, _, _, _, info = env.step(np.tile(env.cfg.robot.nominal_q, (2, 1)))
        seen.append(obs[:, -3:].copy())
        answered.append(info["command"])
    changes = [not np.allclose(a, b) for a, b in zip(seen, seen[1:], strict=False)]
    assert changes == [False, False, False, True, False, False, False, True]
    np.testing.assert_allclose(answered[3], seen[3], atol=1e-6)  # the step answered the old one
    low, high = env.cfg.command_low, env.cfg.command_high
    assert all(((s >= low) & (s <= high)).all() for s in seen)
    env.close()
