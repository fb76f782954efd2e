"""The MuJoCo backend against PyBullet on the same description, and its environment features."""

from __future__ import annotations

import mujoco
import numpy as np
import pybullet
import pytest
from conftest import make_batch
from test_cli import gcpo

from gcpo_cli.robot import RobotDescription
from gcpo_cli.robot.mjcf import to_mjcf

STAND = ("task.initial_joint_noise=0.0",)


def _stand(sim: str, seconds: float = 2.0):
    env = make_batch(1, (f"sim={sim}", *STAND), autoreset=False)
    obs, _ = env.reset(seed=0)
    q0 = obs[:, 10:22].copy()
    for _ in range(int(seconds / env.cfg.control_dt)):
        env.step(q0)
    return env


def test_backends_agree_on_the_standing_robot():
    pb, mj = _stand("pybullet"), _stand("mujoco")
    try:
        a, b = pb.state, mj.state
        assert abs(a.base_pos[0, 2] - b.base_pos[0, 2]) < 0.003  # m
        np.testing.assert_allclose(a.foot_pos, b.foot_pos, atol=0.005)
        np.testing.assert_allclose(a.q, b.q, atol=0.01)
        weight = pb.cfg.robot.total_mass * pb.cfg.gravity
        for s in (a, b):
            assert s.foot_force.sum() == pytest.approx(weight, rel=0.02)
        # the same masses in both engines, and the description's total
        model = mj.sim._models[0]
        body = pb.sim._bodies[0]
        client = pb.sim._clients[0]
        pb_mass = sum(
            pybullet.getDynamicsInfo(body, link, physicsClientId=client)[0]
            for link in range(-1, pybullet.getNumJoints(body, physicsClientId=client))
        )
        assert model.body_mass.sum() == pytest.approx(pb.cfg.robot.total_mass, rel=1e-9)
        assert pb_mass == pytest.approx(pb.cfg.robot.total_mass, rel=1e-9)
    finally:
        pb.close()
        mj.close()


def test_mjcf_carries_the_description_inertias_and_limits():
    robot = RobotDescription.from_config(make_batch(1).cfg.robot.spec)
    model = mujoco.MjModel.from_xml_string(to_mjcf(robot, 0.8, 1.0, 0.0025, 9.81))
    assert model.nu == 12 and model.njnt == 13  # 12 joints + the free joint
    assert model.jnt_range[1:].max() == pytest.approx(robot.spec["joint_limits"]["position"])
    base = model.body("base").id
    np.testing.assert_allclose(model.body_ipos[base], robot.com(0), atol=1e-9)
    assert model.geom("LF_FOOT").size[0] == pytest.approx(robot.foot_radius)


def test_pushes_hanging_and_randomisation_work_on_mujoco():
    env = make_batch(2, ("sim=mujoco", *STAND), autoreset=False)
    try:
        obs, _ = env.reset(seed=0)
        q0 = obs[:, 10:22].copy()
        env.push(np.array([1]), np.array([[0.0, 300.0, 0.0]]), np.array([0.1]))
        for _ in range(40):
            obs, *_, info = env.step(q0)
        assert info["base_twist"][1, 1] > 0.3 and abs(info["base_twist"][0, 1]) < 0.05
        env.hang(np.array([0]), 0.3)
        z = env.state.base_pos[0, 2]
        for _ in range(40):
            env.step(q0 + 0.3)
        assert env.state.base_pos[0, 2] == pytest.approx(z, abs=1e-9)
        assert env.state.foot_force[0].sum() == 0.0
    finally:
        env.close()
    rand = make_batch(2, ("sim=mujoco", "randomization=paper"))
    try:
        rand.reset(seed=1)
        g = [rand.sim._models[i].opt.gravity[2] for i in range(2)]
        assert g[0] != g[1] and all(-10.4 < x < -9.3 for x in g)
        assert rand.sim._models[0].opt.timestep != 0.0025
        for _ in range(20):
            rand.step(np.tile(rand.cfg.robot.nominal_q, (2, 1)))
    finally:
        rand.close()


def test_stages_run_on_mujoco(tmp_path):
    for stage in ("rollout", "gen-reference"):
        res = gcpo(stage, "debug=smoke", "sim=mujoco", "actuator=sea", cwd=tmp_path)
        assert res.returncode == 0, res.stderr
    res = gcpo("train", "debug=smoke", "sim=mujoco", "actuator=sea", "algo=ppo", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    res = gcpo(
        "evaluate", "controller=trot", "debug=smoke", "sim=mujoco", "actuator=sea", cwd=tmp_path
    )
    assert res.returncode == 0, res.stderr


def test_foot_forces_equal_mujocos_contact_forces_under_randomisation():
    env = make_batch(4, ("sim=mujoco", "randomization=paper", "randomization.noise_scale=0.25"))
    try:
        env.reset(seed=0)
        wrench = np.zeros(6)
        for _ in range(150):
            env.step(np.tile(env.cfg.robot.nominal_q, (4, 1)))
            for i in range(4):
                m, d = env.sim._models[i], env.sim._data[i]
                expected = np.zeros(5)
                for c in range(d.ncon):
                    pair = (d.contact[c].geom1, d.contact[c].geom2)
                    other = pair[1] if pair[0] == env.sim._floor else pair[0]
                    mujoco.mj_contactForce(m, d, c, wrench)
                    expected[env.sim._foot_of[other]] += wrench[0]
                np.testing.assert_allclose(env.sim._foot_forces(d), expected[:4], atol=1e-9)
            np.testing.assert_array_equal(env.state.foot_force, env.sim.read().foot_force)
    finally:
        env.close()
