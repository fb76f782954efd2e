"""The force-controlled stance (gcpo_cli/control/balance.py, ``controller=trot_force``)."""

from __future__ import annotations

import dataclasses

import numpy as np

from gcpo_cli.control.balance import BalanceParams, distribute, torque_targets
from gcpo_cli.env.layout import obs_slices
from tests.conftest import make_batch, sea_params, trot_params


def _balance(**changes) -> BalanceParams:
    return dataclasses.replace(BalanceParams.of(trot_params("trot_force").balance), **changes)


def _grasp_wrench(force: np.ndarray, feet: np.ndarray) -> np.ndarray:
    moment = np.cross(feet, force).sum(1)
    return np.concatenate([force.sum(1), moment], axis=1)


def test_forces_make_the_wrench_and_follow_the_load_shares(default_cfg):
    feet = np.tile(default_cfg.robot.nominal_feet, (3, 1, 1))
    feet[1, :, 0] += 0.03  # feet ahead of the base: the weight then needs a pitch moment
    wrench = np.zeros((3, 6))
    wrench[:, 2] = 300.0
    wrench[1, 4] = 300.0 * 0.03  # the moment the shifted feet need so the body does not pitch
    share = np.array([[0.25] * 4, [0.25] * 4, [0.5, 0.0, 0.0, 0.5]])
    b = _balance(regularisation=1e-6, friction=1.0)
    force = distribute(b, wrench, feet, share)
    np.testing.assert_allclose(force[0, :, 2], 75.0, rtol=1e-3)  # four equal shares
    np.testing.assert_allclose(force[0, :, :2], 0.0, atol=1e-3)
    np.testing.assert_allclose(_grasp_wrench(force[:2], feet[:2]), wrench[:2], atol=1e-2)
    assert np.all(force[2, [1, 2]] == 0)  # swing feet carry nothing
    np.testing.assert_allclose(force[2, [0, 3], 2], 150.0, rtol=1e-3)  # a diagonal pair


def test_torque_weighting_unloads_the_joints_and_makes_the_same_wrench(default_cfg):
    """On a diagonal pair the weight leaves a squeeze along the diagonal free. The force cost
    takes none of it; the joint-torque cost takes the squeeze that lowers the legs' torques."""
    from gcpo_cli.robot.kinematics import Geometry, foot_jacobians

    robot = default_cfg.robot
    feet = robot.nominal_feet[None]
    jac = foot_jacobians(Geometry.of([robot]), robot.nominal_q[None])  # level robot: one frame
    wrench = np.array([[0.0, 0.0, 300.0, 0.0, 0.0, 0.0]])
    share = np.array([[0.5, 0.0, 0.0, 0.5]])  # LF and RH down
    b = _balance(friction=1.0, regularisation=1e-4)  # the wrench made to ~0.01 %
    by_force = distribute(b, wrench, feet, share)
    by_torque = distribute(dataclasses.replace(b, torque_weighting=0.05), wrench, feet, share, jac)
    for force in (by_force, by_torque):
        np.testing.assert_allclose(_grasp_wrench(force, feet), wrench, atol=0.1)

    def torques(force: np.ndarray) -> np.ndarray:
        return np.einsum("nlcj,nlc->nlj", jac, force)

    assert np.sum(torques(by_torque) ** 2) < 0.5 * np.sum(torques(by_force) ** 2)
    assert np.abs(by_torque[0, [0, 3], :2]).max() > 1.0  # it squeezes; the force cost does not
    np.testing.assert_allclose(by_force[0, [0, 3], :2], 0.0, atol=1.0)


def test_tangential_forces_stay_in_the_friction_cone(default_cfg, rng):
    feet = np.tile(default_cfg.robot.nominal_feet, (8, 1, 1))
    wrench = rng.normal(0.0, 200.0, (8, 6))
    b = _balance(friction=0.4)
    force = distribute(b, wrench, feet, np.full((8, 4), 0.25))
    assert np.all(force[..., 2] >= 0)
    assert np.all(np.linalg.norm(force[..., :2], axis=-1) <= 0.4 * force[..., 2] + 1e-9)


def test_torque_targets_make_a_pd_drive_push_the_torque(rng):
    """The analytic drive's PD law, tau = k_p (q* - q) - k_d qd, fed the target of
    :func:`torque_targets` with no lead, gives the torque asked for."""
    p = sea_params()
    q, qd, tau = (rng.normal(0.0, s, (4, 12)) for s in (0.5, 3.0, 10.0))
    target = torque_targets(q, qd, tau, p.kp, p.kd, lead=0.0)
    np.testing.assert_allclose(p.kp * (target - q) - p.kd * qd, tau, atol=1e-12)


def test_unloaded_damping_lets_an_unloading_leg_move_unbraked(default_cfg, rng):
    """A stance leg at zero load pushes no force. Without ``unloaded_damping`` its target is its
    measured joints, and the PD drive brakes it by k_d qd (a hind knee at lift-off, measured);
    with it at 1 the drive's torque on the moving leg is zero."""
    from gcpo_cli.control.balance import wrench_targets
    from gcpo_cli.robot.kinematics import Geometry

    robot, p = default_cfg.robot, sea_params()
    geometry = Geometry.of([robot] * 2)
    q = robot.nominal_q + rng.uniform(-0.2, 0.2, (2, 12))
    qd = rng.normal(0.0, 1.5, (2, 12))
    feet = np.tile(robot.nominal_feet, (2, 1, 1))
    wrench = np.tile([0.0, 0.0, 300.0, 0.0, 0.0, 0.0], (2, 1))
    idle = np.zeros((2, 4))  # every leg unloaded
    level = np.tile(np.eye(3), (2, 1, 1))
    for share, braking in ((0.0, -p.kd * qd), (1.0, 0.0 * qd)):
        b = _balance(unloaded_damping=share)
        target = wrench_targets(b, geometry, wrench, feet, idle, idle, q, qd, level, p.kp, p.kd)
        np.testing.assert_allclose(p.kp * (target - q) - p.kd * qd, braking, atol=1e-9)


def test_height_adaptation_raises_the_height_target_with_the_integral_share(default_cfg, rng):
    """``balance.height_adaptation``: with the height integral at its bound (its share the whole
    weight again: drives giving half the torque asked) the force stance aims ``height`` plus the
    adaptation, exactly as a controller told that height; half-way, half of it; with the
    integral at or below zero (nominal or strong drives), ``height`` itself."""
    from gcpo_cli.control.trot import TrotController

    adaptive = trot_params("trot_adaptive_height")
    rise = adaptive.balance["height_adaptation"]
    assert rise > 0 and adaptive.balance["height_integral"] > 0
    fixed = {**adaptive.balance, "height_adaptation": 0.0}
    s_ = obs_slices()
    obs = np.zeros((1, 109))
    obs[:, s_["base_height"]] = adaptive.height - 0.01
    obs[:, s_["joint_position"]] = default_cfg.robot.nominal_q + rng.uniform(-0.1, 0.1, 12)
    obs[:, s_["command"]] = [0.3, 0.0, 0.0]
    bound = 9.81 / adaptive.balance["height_integral"]

    def act(params, share: float) -> np.ndarray:
        trot = TrotController(default_cfg.robot, 1, default_cfg.control_dt, 48.0, params, 1.0)
        trot.still[:] = False
        trot.h_int[:] = share * bound
        return trot.act(obs)

    for share in (1.0, 0.5, 0.0, -1.0):
        told = dataclasses.replace(
            adaptive, balance=fixed, height=adaptive.height + rise * max(share, 0.0)
        )
        np.testing.assert_allclose(act(adaptive, share), act(told, share), atol=1e-12)
    unraised = dataclasses.replace(adaptive, balance=fixed)
    assert np.abs(act(adaptive, 1.0) - act(unraised, 1.0)).max() > 1e-3  # the raise moves legs


def _walk(option: str, forward: float, seconds: float) -> tuple[float, float]:
    """Falls are asserted away; returns the share of steps over the κ joint-acceleration limit
    after the first second, and the mean forward speed then."""
    from gcpo_cli.control.trot import TrotController

    overrides = ("actuator=sea", "task.max_episode_steps=5000", "constraints.eta.enabled=false")
    env = make_batch(1, overrides, autoreset=False)
    obs, _ = env.reset(seed=0, options={"command": np.array([[forward, 0.0, 0.0]])})
    trot = TrotController.for_env(env.cfg, 1, trot_params(option))
    limit = env.cfg.constraints.kappa.joint_acceleration
    over, speed = [], []
    for t in range(int(seconds / env.cfg.control_dt)):
        obs, _, terminated, _, info = env.step(trot.act(obs))
        assert not terminated[0], (option, t)
        if t * env.cfg.control_dt >= 1.0:
            over.append(np.abs(info["joint_acceleration"][0]).max() > limit)
            speed.append(info["base_twist"][0, 0])
    env.close()
    return float(np.mean(over)), float(np.mean(speed))


def test_force_stance_walks_with_fewer_joint_acceleration_violations():
    """The point of the force stance: the kinematic stance leaves the drives' springs wound at
    lift-off (κ q̈ on ~15 % of steps at 0.5 m/s on ``actuator=sea``); unloaded before lift-off,
    with the swing starting where the foot is, the same gait breaks the limit a fraction as
    often (measured here: 2.8 % against 14.9 %) and tracks the speed."""
    kinematic, _ = _walk("trot_omni", 0.5, 3.0)
    forced, speed = _walk("trot_force", 0.5, 3.0)
    assert forced < 0.6 * kinematic, (forced, kinematic)
    assert abs(speed - 0.5) < 0.06, speed


def _on_a_weak_knee(option: str, forward: float, seconds: float) -> tuple[np.ndarray, float]:
    """(steps, 4) base twist (3) and height of the trot ``option`` commanded ``forward`` m/s on
    ``actuator=sea`` with the LF knee drive at half its gain (the weak-actuator scenario's), and
    the control step; falls (below 0.25 m, or tilted) asserted away."""
    from gcpo_cli.control.trot import TrotController

    weak = ["1"] * 12
    weak[2] = "0.5"  # LF_KFE
    overrides = (
        "actuator=sea",
        f"+actuator.position_gain_scale=[{','.join(weak)}]",
        "task.max_episode_steps=5000",
        "constraints.eta.enabled=false",
    )
    env = make_batch(1, overrides, autoreset=False)
    obs, _ = env.reset(seed=0, options={"command": np.array([[forward, 0.0, 0.0]])})
    trot = TrotController.for_env(env.cfg, 1, trot_params(option))
    trace = []
    for t in range(int(seconds / env.cfg.control_dt)):
        obs, _, terminated, _, info = env.step(trot.act(obs))
        assert not terminated[0], t
        trace.append([*info["base_twist"][0], obs[0, 0]])
    env.close()
    return np.array(trace), env.cfg.control_dt


def test_force_stance_holds_a_standing_robot_over_its_feet_with_a_weak_knee():
    """Standing, the force stance's velocity and yaw integrals hold the body where it stopped.
    They used to be cleared at every step of a zero command, as the kinematic stance's are; then
    a drive at half its gain (the weak-actuator scenario's LF knee) pushed the body sideways at
    ~0.2 m/s, off its feet, and it fell within 2.5 s (measured here and on the actuator network).
    Now it lurches ~0.12 m as it lands on the weak leg and then stays put, at its height (no
    fall: not below 0.25 m; with the height law's lift bounded at 2 m/s^2 it sank to 0.19 m)."""
    trace, dt = _on_a_weak_knee("trot_force", 0.0, 4.0)
    travelled = trace[int(2.0 / dt) :, :2].sum(axis=0) * dt  # after the landing's first 2 s
    assert np.linalg.norm(travelled) < 0.01, travelled


def test_torque_weighted_stance_walks_on_a_weak_knee_at_its_height():
    """controller=trot_force_torque with the LF knee drive at half its gain walks 0.5 m/s at its
    standing height. trot_force sinks there and falls within 2 s (measured here), and with a
    bound on its height law it crawled on at 0.19-0.22 m (the fall test was at 0.15 m then)."""
    trace, dt = _on_a_weak_knee("trot_force_torque", 0.5, 4.0)
    walked = trace[int(1.0 / dt) :]  # after the first second
    assert abs(walked[:, 0].mean() - 0.5) < 0.1, walked[:, 0].mean()
    assert walked[:, 3].min() > 0.4, walked[:, 3].min()


def _height_on_weak_drives(height_integral: float) -> tuple[float, float]:
    """The mean base height over the last 1.5 s of 3 s at 0.8 m/s, with every drive of
    ``actuator=sea`` at 60 % of its gain (the paper's torque scale reaches 50 %), of
    trot_force_torque with ``balance.height_integral`` set; and the height it aims for."""
    from gcpo_cli.control.trot import TrotController

    weak = ",".join(["0.6"] * 12)
    overrides = ("actuator=sea", f"+actuator.position_gain_scale=[{weak}]")
    env = make_batch(1, (*overrides, "task.max_episode_steps=5000"), autoreset=False)
    obs, _ = env.reset(seed=0, options={"command": np.array([[0.8, 0.0, 0.0]])})
    params = trot_params("trot_force_torque")
    balance = {**params.balance, "height_integral": height_integral}
    trot = TrotController.for_env(env.cfg, 1, dataclasses.replace(params, balance=balance))
    heights = []
    for t in range(int(3.0 / env.cfg.control_dt)):
        obs, _, terminated, _, _ = env.step(trot.act(obs))
        assert not terminated[0], t
        heights.append(obs[0, 0])
    env.close()
    return float(np.mean(heights[len(heights) // 2 :])), params.height


def test_the_height_integral_holds_the_body_up_on_weak_drives():
    """Drives at 60 % of their gain deliver 60 % of the stance torques asked of them, and the
    height law's proportional part alone leaves the body ~2 cm low (measured here: 0.428 m of
    0.45); with the integral (trot_force_torque's 400 1/s^3) it walks at its height."""
    held, target = _height_on_weak_drives(400.0)
    sagged, _ = _height_on_weak_drives(0.0)
    assert abs(held - target) < 0.005, held
    assert sagged < target - 0.015, sagged
