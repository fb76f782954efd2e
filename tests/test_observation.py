"""The 109-dimensional observation, index by index, on a crafted simulator state."""

from __future__ import annotations

import numpy as np

from gcpo_cli.env.layout import OBS_DIM, obs_names, obs_slices
from gcpo_cli.rotations import euler_to_quat, quat_to_matrix
from tests.conftest import make_batch


def test_layout_is_the_papers_order():
    s = obs_slices()
    assert OBS_DIM == 109
    assert [(k, v.start, v.stop) for k, v in s.items()] == [
        ("base_height", 0, 1),
        ("orientation", 1, 4),
        ("linear_velocity", 4, 7),
        ("angular_velocity", 7, 10),
        ("joint_position", 10, 22),
        ("previous_actions", 22, 70),
        ("joint_velocity", 70, 106),
        ("command", 106, 109),
    ]
    names = obs_names()
    assert names[10] == "joint_position_LF_HAA" and names[22] == "action_t-1_LF_HAA"
    assert names[70] == "joint_velocity_t-0_LF_HAA" and names[106] == "command_forward"


def test_observation_on_crafted_state():
    env = make_batch(1)
    env.reset(seed=0)
    rpy = np.array([[0.1, -0.2, 0.7]])
    quat = euler_to_quat(rpy)
    rot = quat_to_matrix(quat)[0]
    pos = np.array([[0.3, -0.1, 0.55]])
    v_world, w_world = np.array([[0.4, -0.3, 0.05]]), np.array([[0.2, 0.1, -0.6]])
    q = env.cfg.robot.nominal_q[None] + np.linspace(-0.1, 0.1, 12)
    qd = np.linspace(-2.0, 2.0, 12)[None]
    env.sim.set_gravity(np.array([0]), np.zeros((1, 3)))
    env.sim.reset_state(np.array([0]), pos, quat, v_world, w_world, q, qd)
    env.state = env.sim.read()
    history = np.arange(48, dtype=float).reshape(1, 4, 12) / 100
    env._action_hist[:] = history
    env._qd_hist[:] = qd[:, None, :] * np.array([1.0, 0.5, 0.25])[None, :, None]
    env.command[:] = [0.5, -0.2, 0.3]

    obs = env._observe(None)[0].astype(float)
    s = obs_slices()
    assert np.isclose(obs[0], 0.55, atol=1e-6)
    np.testing.assert_allclose(obs[s["orientation"]], rpy[0], atol=1e-6)
    np.testing.assert_allclose(obs[s["linear_velocity"]], rot.T @ v_world[0], atol=1e-5)
    np.testing.assert_allclose(obs[s["angular_velocity"]], rot.T @ w_world[0], atol=1e-5)
    np.testing.assert_allclose(obs[s["joint_position"]], q[0], atol=1e-6)
    np.testing.assert_allclose(obs[s["previous_actions"]], history.ravel(), atol=1e-6)
    np.testing.assert_allclose(obs[70:82], qd[0], atol=1e-5)
    np.testing.assert_allclose(obs[82:94], qd[0] * 0.5, atol=1e-5)
    np.testing.assert_allclose(obs[94:106], qd[0] * 0.25, atol=1e-5)
    np.testing.assert_allclose(obs[s["command"]], [0.5, -0.2, 0.3], atol=1e-6)
    env.close()


def test_histories_shift_by_one_step():
    env = make_batch(1)
    obs0, _ = env.reset(seed=0)
    q0 = env.cfg.robot.nominal_q
    a1, a2 = q0 + 0.01, q0 - 0.02
    obs1, *_ = env.step(a1[None])
    obs2, *_ = env.step(a2[None])
    np.testing.assert_allclose(obs2[0, 22:34], a2, atol=1e-6)  # J^des_{t-1}
    np.testing.assert_allclose(obs2[0, 34:46], a1, atol=1e-6)  # J^des_{t-2}
    np.testing.assert_allclose(obs2[0, 82:94], obs1[0, 70:82], atol=1e-6)  # dJ_{t-1}
    env.close()
