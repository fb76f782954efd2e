"""Controllers: the leg IK against forward kinematics, the stand and trot controllers in the env."""

from __future__ import annotations

import numpy as np

from gcpo_cli.control.ik import foot_jacobians, leg_ik
from gcpo_cli.robot.kinematics import Geometry, legs
from tests.conftest import trot_batch


def test_ik_round_trips_forward_kinematics(default_cfg, rng):
    robot = default_cfg.robot
    q = robot.nominal_q + rng.uniform(-0.4, 0.4, (300, 12))
    feet = robot.foot_positions(q)
    solved = leg_ik(robot, feet)
    np.testing.assert_allclose(solved, q, atol=1e-9)
    np.testing.assert_allclose(robot.foot_positions(solved), feet, atol=1e-12)


def test_foot_jacobian_predicts_small_motions(default_cfg, rng):
    robot = default_cfg.robot
    geometry = Geometry.of([robot])
    q = robot.nominal_q[None] + rng.uniform(-0.3, 0.3, (1, 12))
    dq = 1e-4 * rng.standard_normal((1, 12))
    jac = foot_jacobians(geometry, q)
    predicted = legs(geometry, q).feet + np.einsum("nlcj,nlj->nlc", jac, dq.reshape(1, 4, 3))
    np.testing.assert_allclose(legs(geometry, q + dq).feet, predicted, atol=1e-7)


def test_trot_in_place_keeps_two_feet_down():
    env, trot, obs = trot_batch(0)
    contacts = []
    for t in range(int(3.0 / env.cfg.control_dt)):
        obs, _, terminated, _, _ = env.step(trot.act(obs))
        assert not terminated[0], t
        if t > 50:
            contacts.append((env.state.foot_force[0] > env.cfg.contact_threshold).sum())
        swinging = ~trot.stance[0]
        assert swinging.sum() in (0, 2) and (
            not swinging.any()
            or swinging.tolist() in ([False, True, True, False], [True, False, False, True])
        )
    assert min(contacts) >= 2
    assert obs[0, 0] > 0.4 and np.abs(obs[0, 1:3]).max() < 0.1
    assert np.hypot(*env.state.base_pos[0, :2]) < 0.1  # stays on the spot
    env.close()
