"""The parametric description: figures, mirroring, scaling, and FK against PyBullet."""

from __future__ import annotations

import numpy as np
import pybullet

from gcpo_cli.robot import JOINT_NAMES, to_urdf
from gcpo_cli.robot.names import N_LINKS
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


def test_batched_kinematics_match_pybullet_link_states(default_cfg, rng):
    """Feet, their velocities and the centre of mass against PyBullet's own link states."""
    robot = default_cfg.robot.scaled(
        rng.uniform(0.9, 1.1, N_LINKS), rng.uniform(0.95, 1.05, N_LINKS)
    )
    sim = PyBulletSim(1, robot, 0.8, 1.0)
    try:
        body, c = sim._bodies[0], sim._clients[0]
        sim.set_gravity(np.array([0]), np.zeros((1, 3)))
        rpy_quat = pybullet.getQuaternionFromEuler([0.2, -0.1, 0.5])
        q = robot.nominal_q + rng.uniform(-0.4, 0.4, 12)
        qd = rng.uniform(-3.0, 3.0, 12)
        v, w = np.array([[0.3, -0.2, 0.1]]), np.array([[0.4, 0.5, -0.6]])
        sim.reset_state(
            np.array([0]),
            np.array([[0.0, 0.0, 1.0]]),
            np.array([rpy_quat]),
            v,
            w,
            q[None],
            qd[None],
        )
        state = sim.read()
        links = pybullet.getLinkStates(
            body, list(range(16)), computeLinkVelocity=1, physicsClientId=c
        )
        feet = [links[leg * 4 + 3] for leg in range(4)]
        np.testing.assert_allclose(state.foot_pos[0], [f[0] for f in feet], atol=1e-6)
        np.testing.assert_allclose(state.foot_vel[0], [f[6] for f in feet], atol=1e-5)
        masses = [pybullet.getDynamicsInfo(body, j, physicsClientId=c)[0] for j in range(-1, 16)]
        base_com = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)[0]
        base_vel = pybullet.getBaseVelocity(body, physicsClientId=c)[0]
        points = np.array([base_com] + [s[0] for s in links])
        vels = np.array([base_vel] + [s[6] for s in links])
        np.testing.assert_allclose(state.com_pos[0], masses @ points / sum(masses), atol=1e-6)
        np.testing.assert_allclose(state.com_vel[0], masses @ vels / sum(masses), atol=1e-5)
    finally:
        sim.close()
