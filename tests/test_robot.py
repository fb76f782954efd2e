"""The parametric description: figures, mirroring, scaling, and FK against PyBullet."""

from __future__ import annotations

import numpy as np
import pybullet

from gcpo_cli.robot import JOINT_NAMES, to_urdf
from gcpo_cli.robot.description import N_LINKS
from gcpo_cli.sim.pybullet_sim import PyBulletSim


def test_masses_match_the_published_figures(default_cfg):
    robot = default_cfg.robot
    assert np.isclose(robot.total_mass, 17.0 + 4 * (1.442 + 1.699 + 0.21))
    assert JOINT_NAMES[:3] == ("LF_HAA", "LF_HFE", "LF_KFE") and JOINT_NAMES[-1] == "RH_KFE"


def test_legs_are_mirror_images(default_cfg):
    feet = default_cfg.robot.nominal_feet  # LF, RF, LH, RH
    np.testing.assert_allclose(feet[1], feet[0] * [1, -1, 1])
    np.testing.assert_allclose(feet[2], feet[0] * [-1, 1, 1])
    np.testing.assert_allclose(feet[3], feet[0] * [-1, -1, 1])
    # knees bend towards each other: front feet ahead of the front hips, hind behind the hind hips
    assert feet[0, 0] > 0.277 and feet[2, 0] < -0.277


def test_scaling_rebuilds_mass_and_inertia(default_cfg):
    robot = default_cfg.robot
    mass = np.full(N_LINKS, 1.05)
    size = np.full(N_LINKS, 0.97)
    scaled = robot.scaled(mass, size)
    assert np.isclose(scaled.total_mass, 1.05 * robot.total_mass)
    np.testing.assert_allclose(scaled.inertia(0), robot.inertia(0) * 1.05 * 0.97**2)
    np.testing.assert_allclose(scaled.leg("LF").kfe_origin, robot.leg("LF").kfe_origin * 0.97)
    assert scaled.digest() != robot.digest()
    urdf = to_urdf(scaled)
    assert urdf.count("<link ") == 1 + 4 * 4 and urdf.count('type="revolute"') == 12


def test_forward_kinematics_matches_pybullet(default_cfg, rng):
    robot = default_cfg.robot
    sim = PyBulletSim(1, robot, 0.8, 1.0)
    try:
        sim.set_gravity(np.array([0]), np.zeros((1, 3)))
        for _ in range(5):
            q = robot.nominal_q + rng.uniform(-0.5, 0.5, 12)
            pos = np.array([[0.1, -0.2, 1.0]])
            sim.reset_state(
                np.array([0]),
                pos,
                np.array([[0, 0, 0, 1.0]]),
                np.zeros((1, 3)),
                np.zeros((1, 3)),
                q[None],
                np.zeros((1, 12)),
            )
            state = sim.read()
            np.testing.assert_allclose(state.base_pos, pos, atol=1e-9)
            np.testing.assert_allclose(state.q[0], q, atol=1e-9)
            np.testing.assert_allclose(state.foot_pos[0] - pos, robot.foot_positions(q), atol=1e-6)
    finally:
        sim.close()


def test_pybullet_total_mass(default_cfg):
    robot = default_cfg.robot
    sim = PyBulletSim(1, robot, 0.8, 1.0)
    try:
        body, c = sim._bodies[0], sim._clients[0]
        total = sum(pybullet.getDynamicsInfo(body, j, physicsClientId=c)[0] for j in range(-1, 16))
        assert np.isclose(total, robot.total_mass)
    finally:
        sim.close()
