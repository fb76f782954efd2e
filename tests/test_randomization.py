"""Domain randomisation: every draw inside its configured range, noise of the right size."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from gcpo_cli.env.factory import env_config
from gcpo_cli.env.randomize import StepNoise, draw_command, draw_episode
from gcpo_cli.errors import ConfigError
from gcpo_cli.hydra_configs import compose
from gcpo_cli.robot.names import N_LINKS
from tests.conftest import make_batch


@pytest.fixture(scope="module")
def paper_cfg():
    return env_config(compose("env_info", ["randomization=paper"]))


def test_episode_draws_stay_in_their_ranges(paper_cfg):
    rng = np.random.default_rng(0)
    r = paper_cfg.randomization
    for s_c in (0.0, 0.4, 1.0):
        for _ in range(200):
            d = draw_episode(paper_cfg, rng, s_c)
            g = paper_cfg.gravity
            assert r.gravity[0] * g <= d.gravity <= r.gravity[1] * g
            assert 0.5 <= d.torque_scale <= 2.0
            assert 1.0 - s_c / 4.0 <= d.k_damp <= 1.0
            assert 0.00225 <= d.control_dt <= 0.00275
            assert np.all((d.robot.mass_scale >= 0.93) & (d.robot.mass_scale <= 1.07))
            assert np.all((d.robot.size_scale >= 0.97) & (d.robot.size_scale <= 1.05))
            assert np.all(d.command >= paper_cfg.command_low)
            assert np.all(d.command <= paper_cfg.command_high)
            assert d.robot.mass_scale.shape == (N_LINKS,)


def test_one_axis_commands_move_along_one_axis_at_a_time():
    cfg = env_config(compose("env_info", ["task.command_axes=one"]))
    rng = np.random.default_rng(0)
    commands = np.array([draw_command(cfg, rng) for _ in range(600)])
    moving = commands != 0
    assert (moving.sum(axis=1) == 1).all()  # exactly one axis, every time
    assert np.allclose(moving.mean(axis=0), 1 / 3, atol=0.07)  # the three axes evenly
    assert np.all(commands >= cfg.command_low) and np.all(commands <= cfg.command_high)
    with pytest.raises(ConfigError, match="task.command"):
        env_config(compose("env_info", ["task.command_axes=one", "task.command.forward=[0.2,1]"]))
    with pytest.raises(ConfigError, match="task.command_axes"):
        env_config(compose("env_info", ["task.command_axes=some"]))


def test_randomisation_off_gives_the_nominal_episode(default_cfg):
    d = draw_episode(default_cfg, np.random.default_rng(0), 1.0)
    assert d.gravity == default_cfg.gravity and d.torque_scale == 1.0 and d.k_damp == 1.0
    assert d.control_dt == default_cfg.control_dt and d.robot.digest() == default_cfg.robot.digest()


def test_noise_has_the_papers_standard_deviations(paper_cfg):
    noise = StepNoise(paper_cfg, np.random.SeedSequence(0).spawn(4000))
    obs, act = noise.draw(0.5)
    expected = 0.5 * paper_cfg.randomization.obs_std
    np.testing.assert_allclose(obs.std(axis=0), expected, rtol=0.08, atol=1e-12)
    assert expected[0] == 0.01 and expected[1] == 0.05 and expected[30] == 0.0  # b_h, O, J^des
    np.testing.assert_allclose(act.std(axis=0), 0.5 * 0.04, rtol=0.08)
    assert noise.draw(0.0) == (None, None)
    later = np.stack([noise.draw(0.5)[1] for _ in range(200)])  # across block refills
    np.testing.assert_allclose(later.std(axis=(0, 1)), 0.5 * 0.04, rtol=0.05)


def test_rebuilt_robot_in_the_simulator_has_the_drawn_masses(paper_cfg):
    env = make_batch(2, ("randomization=paper",))
    env.reset(seed=7)
    for i in range(2):
        body, c = env.sim._bodies[i], env.sim._clients[i]
        total = sum(pybullet.getDynamicsInfo(body, j, physicsClientId=c)[0] for j in range(-1, 16))
        assert total == pytest.approx(env.draws[i].robot.total_mass)
        gravity = pybullet.getPhysicsEngineParameters(physicsClientId=c)["gravityAccelerationZ"]
        assert gravity == pytest.approx(-env.draws[i].gravity)
        assert env.sim._dt[i] == pytest.approx(env.draws[i].control_dt)
    assert env.draws[0].robot.digest() != env.draws[1].robot.digest()
    env.close()


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("randomization.gravity.range=[1.2,0.9]", "randomization.gravity.range"),
        ("randomization.torque_scale.range=[-1,2]", "randomization.torque_scale.range"),
        ("randomization.noise_scale=1.5", "randomization.noise_scale"),
        ("randomization.control_dt.range=[0.0,0.003]", "randomization.control_dt.range"),
        (
            "randomization.observation_noise.std.orientation=-0.1",
            "randomization.observation_noise.std.orientation",
        ),
    ],
)
def test_out_of_range_randomisation_is_rejected(override, key):
    with pytest.raises(ConfigError) as err:
        env_config(compose("env_info", ["randomization=paper", override]))
    assert err.value.key == key
