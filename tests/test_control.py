"""Controllers: the leg IK against forward kinematics, the stand and trot controllers in the env."""

from __future__ import annotations

import numpy as np

from gcpo_cli.control.ik import joint_path_derivatives, leg_ik
from gcpo_cli.env.layout import obs_slices
from gcpo_cli.robot.kinematics import Geometry, foot_jacobians, legs
from tests.conftest import make_batch, trot_batch, trot_params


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


def _trot_with(cfg, **params):
    from gcpo_cli.control.trot import TrotController

    return TrotController(cfg.robot, 2, cfg.control_dt, 48.0, trot_params(**params))


def path_derivatives(trot, s, liftoff, ground, touchdown):
    """The swing path at phases ``s`` and its first and second derivatives in ``s``."""
    stance = np.zeros((1, 4), dtype=bool)
    gains = trot.p.scheduled(np.zeros(1))  # standing's: the slow end of the schedule
    h = 1e-4

    def at(x):
        phase = np.full((1, 4), x)
        return trot._swing_path(phase, liftoff, ground, touchdown, stance, gains, clip=False)

    path, before, after = at(s), at(s - h), at(s + h)
    return path, (after - before) / (2 * h), (after - 2 * path + before) / h**2


def test_smooth_swing_path_has_smooth_ends_and_reaches_the_clearance(default_cfg, rng):
    """``swing_profile: smooth``: at lift-off and touchdown the path starts and ends at the
    stance feet's speed with zero acceleration in x, y and z (the cosine lift and the cubic
    Hermite jump in acceleration there), and lifts the foot to ``clearance`` at mid-swing."""
    liftoff, touchdown = rng.uniform(-0.4, 0.4, (2, 1, 4, 2))
    ground = rng.uniform(-0.2, 0.2, (1, 4, 2))  # per unit swing phase
    smooth, cosine = (_trot_with(default_cfg, swing_profile=p) for p in ("smooth", "cosine"))
    floor = -smooth._foot_centre_height
    for s, end in ((0.0, liftoff), (1.0, touchdown)):
        path, speed, accel = path_derivatives(smooth, s, liftoff, ground, touchdown)
        np.testing.assert_allclose(path[..., :2], end, atol=1e-12)
        np.testing.assert_allclose(path[..., 2], floor, atol=1e-12)
        np.testing.assert_allclose(speed[..., :2], ground, atol=1e-6)
        np.testing.assert_allclose(speed[..., 2], 0.0, atol=1e-6)
        np.testing.assert_allclose(accel, 0.0, atol=1e-3)
        old = path_derivatives(cosine, s, liftoff, ground, touchdown)[2]
        assert np.abs(old[..., 2]).min() > 0.9 * 2 * np.pi**2 * cosine.p.clearance
        assert np.abs(old[..., :2]).max() > 0.1
    path = path_derivatives(smooth, 0.5, liftoff, ground, touchdown)[0]
    np.testing.assert_allclose(path[..., 2], floor + smooth.p.clearance, atol=1e-12)
    phases = np.linspace(0.0, 1.0, 201)
    heights = [path_derivatives(smooth, x, liftoff, ground, touchdown)[0][0, 0, 2] for x in phases]
    assert max(heights) <= floor + smooth.p.clearance + 1e-12 and min(heights) >= floor - 1e-12


def test_every_swing_profile_leaves_and_meets_the_ground_at_the_stance_speed(default_cfg, rng):
    """Each ``swing_profile``: lift-off and touchdown at the stance feet's speed, on the ground
    with zero vertical speed, at ``clearance`` at mid-swing."""
    from gcpo_cli.control.trot_params import SWING_PROFILES

    liftoff, touchdown = rng.uniform(-0.4, 0.4, (2, 1, 4, 2))
    ground = rng.uniform(-0.2, 0.2, (1, 4, 2))
    for profile in SWING_PROFILES:
        trot = _trot_with(default_cfg, swing_profile=profile)
        floor = -trot._foot_centre_height
        for s, end in ((0.0, liftoff), (1.0, touchdown)):
            path, speed, _ = path_derivatives(trot, s, liftoff, ground, touchdown)
            np.testing.assert_allclose(path[..., :2], end, atol=1e-12, err_msg=profile)
            np.testing.assert_allclose(path[..., 2], floor, atol=1e-12, err_msg=profile)
            np.testing.assert_allclose(speed[..., :2], ground, atol=1e-6, err_msg=profile)
            np.testing.assert_allclose(speed[..., 2], 0.0, atol=1e-6, err_msg=profile)
        path = path_derivatives(trot, 0.5, liftoff, ground, touchdown)[0]
        np.testing.assert_allclose(path[..., 2], floor + trot.p.clearance, atol=1e-12)


def test_the_swing_clearance_follows_the_speed_schedule(default_cfg, rng):
    """``controller=trot_low_swing``: feet lifted 5 cm up to slow_speed, 8 cm from fast_speed
    on, blended between; the lift-off and touchdown heights do not move."""
    from gcpo_cli.control.trot import TrotController

    params = trot_params("trot_low_swing")
    trot = TrotController(default_cfg.robot, 1, default_cfg.control_dt, 48.0, params)
    liftoff, touchdown = rng.uniform(-0.4, 0.4, (2, 1, 4, 2))
    ground, stance = np.zeros((1, 4, 2)), np.zeros((1, 4), dtype=bool)
    floor = -trot._foot_centre_height
    middle = (params.slow_speed + params.fast_speed) / 2
    for speed, height in ((0.0, 0.05), (params.slow_speed, 0.05), (middle, 0.065), (1.0, 0.08)):
        gains = params.scheduled(np.array([speed]))
        depth = params.touchdown_depth  # aimed below the ground, smoothstepped in
        for s, lift in ((0.5, height - depth / 2), (0.0, 0.0), (1.0, -depth)):
            path = trot._swing_path(np.full((1, 4), s), liftoff, ground, touchdown, stance, gains)
            np.testing.assert_allclose(path[..., 2], floor + lift, atol=1e-12, err_msg=speed)


def test_stance_forces_sum_to_the_lateral_force_and_the_yaw_moment(default_cfg):
    from gcpo_cli.control.stance_forces import stance_forces

    trot = _trot_with(default_cfg, lateral_force_gain=300.0, yaw_force_gain=200.0)
    trot.feet[..., :2] += np.array([[0.03, -0.02], [0.0, 0.01], [-0.05, 0.0], [0.02, 0.04]])
    share = np.array([[0.5, 0.0, 0.0, 0.5], [0.3, 0.2, 0.2, 0.3]])
    pushed = np.array([[0.2, -0.4], [-0.1, 0.3]])  # lateral m/s, yaw rad/s
    xy, forward = trot.feet[..., :2], trot.v_ref[:, 0]
    force = stance_forces(trot.p, share, pushed, xy, forward)
    assert np.all(force[0, [1, 2]] == 0) and np.any(force[0, [0, 3]])  # only stance feet push
    lateral_only = stance_forces(trot.p, share, pushed * [1, 0], xy, forward)
    np.testing.assert_allclose(lateral_only[..., 1].sum(1), 300.0 * pushed[:, 0])
    np.testing.assert_allclose(lateral_only[..., 0], 0.0)
    yaw_only = stance_forces(trot.p, share, pushed * [0, 1], xy, forward)
    moment = (xy[..., 0] * yaw_only[..., 1] - xy[..., 1] * yaw_only[..., 0]).sum(1)
    np.testing.assert_allclose(moment, 200.0 * pushed[:, 1])


def test_omnidirectional_trot_turns_in_place_and_walks_sideways_on_the_drive_model():
    """The stance forces at work: on ``actuator=sea`` (k_p 48, lag) the kinematic trot alone
    turned 0.0 of a 0.5 rad/s command and rolled over at 0.5 m/s sideways."""
    from gcpo_cli.control.trot import TrotController, TrotParams
    from gcpo_cli.env.factory import env_config
    from gcpo_cli.hydra_configs import compose

    cfg = compose("gen_reference", ["actuator=sea", "controller=trot_omni"])
    overrides = ("actuator=sea", "task.max_episode_steps=5000", "constraints.eta.enabled=false")
    env = make_batch(2, overrides, autoreset=False)
    command = np.array([[0.0, 0.0, 0.5], [0.0, 0.5, 0.0]])
    obs, _ = env.reset(seed=0, options={"command": command})
    dt = env.cfg.control_dt
    trot = TrotController(
        env.cfg.robot, 2, dt, env_config(cfg).kp, TrotParams.from_config(cfg.controller)
    )
    reached = []
    for t in range(int(3.0 / dt)):
        obs, _, terminated, _, _ = env.step(trot.act(obs))
        assert not terminated.any(), t
        if t * dt >= 1.0:
            reached.append(obs[:, [5, 9]].copy())  # lateral velocity, yaw rate
    mean = np.mean(reached, axis=0)
    env.close()
    assert 0.4 < mean[0, 1] < 0.6 and abs(mean[0, 0]) < 0.05  # turns, does not drift
    assert 0.4 < mean[1, 0] < 0.6 and abs(mean[1, 1]) < 0.1  # walks sideways, does not turn


def test_swing_feedforward_lets_the_drives_follow_the_swing_path():
    """On ``actuator=sea`` (k_p 48, k_d 1, delay, 40 Hz lag) a hanging leg lags its swing path;
    the feed-forward (I q_dd + k_d q_d) / k_p takes most of that lag away (measured on the ground
    at 0.8 m/s: the hip 0.3 rad behind, the front foot landing late at ~2 m/s)."""
    from gcpo_cli.control.trot import TrotController, TrotParams
    from gcpo_cli.hydra_configs import compose

    cfg = compose("gen_reference", ["actuator=sea", "controller=trot_omni"])
    env = make_batch(2, ("actuator=sea", "task.max_episode_steps=5000"), autoreset=False)
    command = np.array([[0.8, 0.0, 0.0]] * 2)
    obs, _ = env.reset(seed=0, options={"command": command})
    env.hang(np.arange(2), 0.3)
    # in the air the velocity feedback would wind up and stretch the swings out of reach
    fixed = dict(fast={}, stance_gain=0.0, velocity_integral=0.0, raibert_gain=0.0)
    trots = [
        TrotController.for_env(
            env.cfg,
            1,
            TrotParams.from_config({**cfg.controller, **fixed, "swing_feedforward": share}),
        )
        for share in (0.0, 1.0)
    ]
    joints = obs_slices()["joint_position"]
    assert trots[1].kd == env.cfg.kd > 0  # the drive's damping, read from the actuator config
    lag = [[], []]
    for t in range(int(2.0 / env.cfg.control_dt)):
        action = np.concatenate([trot.act(obs[i : i + 1]) for i, trot in enumerate(trots)])
        obs, *_ = env.step(action)
        for i, trot in enumerate(trots):
            swinging = np.repeat(~trot.stance[0], 3)
            if t * env.cfg.control_dt > 0.5 and swinging.any():
                planned = leg_ik(env.cfg.robot, trot.feet)[0]  # the body is held level
                lag[i].append(np.abs(obs[i, joints] - planned)[swinging].mean())
    env.close()
    plain, fed = (float(np.mean(x)) for x in lag)
    assert fed < 0.7 * plain, (plain, fed)  # measured: 0.15 rad -> 0.08 rad


def test_liftoff_damping_fade_feeds_the_measured_speeds_damping_into_the_lift(default_cfg, rng):
    """``liftoff_damping_fade``: a lifted leg's targets carry k_d qd / k_p of its measured
    joint speeds, fading from 1 at lift-off to 0 at that share of the swing; stance legs and
    later swing are as without it."""
    from gcpo_cli.control.trot import TrotController

    on = trot_params("trot_damped_liftoff")
    off = trot_params("trot_damped_liftoff", liftoff_damping_fade=0.0)
    s_ = obs_slices()
    obs = np.zeros((1, 109))
    obs[:, s_["base_height"]] = on.height
    obs[:, s_["joint_position"]] = default_cfg.robot.nominal_q
    obs[:, s_["joint_velocity"]] = rng.normal(0.0, 2.0, (1, 36))
    obs[:, s_["command"]] = [0.5, 0.0, 0.0]
    kp, kd = 48.0, 1.0
    for phase in (on.duty + 0.01, on.duty + 0.2):  # LF and RH just lifted, and later in swing
        actions = []
        for params in (on, off):
            trot = TrotController(default_cfg.robot, 1, default_cfg.control_dt, kp, params, kd)
            trot.still[:] = False
            trot.phase[:] = phase
            actions.append(trot.act(obs))
        s = np.clip((trot.leg_phase() - on.duty) / (1.0 - on.duty), 0.0, 1.0)
        fade = np.clip(1.0 - s / on.liftoff_damping_fade, 0.0, 1.0) * ~trot.stance
        expected = kd * obs[:, s_["joint_velocity"]][:, :12] / kp * np.repeat(fade, 3, axis=1)
        np.testing.assert_allclose(actions[0] - actions[1], expected, atol=1e-12)
        assert np.any(expected) == (phase < on.duty + 0.1)


def test_omnidirectional_trot_targets_have_no_one_step_jumps_at_speed():
    """A clone learns the teacher's action from what it observes; one-step target jumps are not
    in that. Two were measured and removed: the swing path's derivatives clipped at lift-off and
    touchdown (jumps of ~5 rad), and the feed-forward switched on and off there (~0.9 rad)."""
    from gcpo_cli.control.trot import TrotController, TrotParams
    from gcpo_cli.hydra_configs import compose

    cfg = compose("gen_reference", ["actuator=sea", "controller=trot_omni"])
    overrides = ("actuator=sea", "task.max_episode_steps=5000", "constraints.eta.enabled=false")
    env = make_batch(1, overrides, autoreset=False)
    obs, _ = env.reset(seed=0, options={"command": np.array([[0.8, 0.0, 0.0]])})
    trot = TrotController.for_env(env.cfg, 1, TrotParams.from_config(cfg.controller))
    actions = []
    for _ in range(int(2.5 / env.cfg.control_dt)):
        actions.append(trot.act(obs)[0])
        obs, _, terminated, _, _ = env.step(actions[-1][None])
        assert not terminated[0]
    env.close()
    assert trot.v_ref[0, 0] > trot.p.fast_speed  # the feed-forward at its fast share
    jumps = np.abs(np.diff(actions[200:], axis=0)).max(axis=1)
    assert jumps.max() < 0.5, jumps.max()  # unfaded (swing_feedforward_fade=0): 0.73 here


def test_the_trot_and_the_drives_are_tuned_for_the_default_gravity(default_cfg):
    from gcpo_cli.robot.description import TUNED_GRAVITY

    assert default_cfg.gravity == TUNED_GRAVITY


def test_a_scheduled_period_quickens_the_step_at_speed():
    """fast.period (controller=trot_omni_quick): the gait clock runs at 1 / period, the period
    blended on the ramped forward speed like the other scheduled gains; trot_omni's stays 0.5 s."""
    from gcpo_cli.control.trot import TrotController

    env = make_batch(1, ("task.max_episode_steps=5000",), autoreset=False)
    obs, _ = env.reset(seed=0, options={"command": np.array([[0.8, 0.0, 0.0]])})
    env.close()
    dt = env.cfg.control_dt
    rates = {}
    for option in ("trot_omni", "trot_omni_quick"):
        trot = TrotController(env.cfg.robot, 1, dt, env.cfg.kp, trot_params(option))
        rate = []
        for _ in range(int(2.0 / dt)):  # the reference ramps to 0.8 m/s (1.25, then 0.5 m/s^2)
            before = trot.phase.copy()
            trot.act(obs)
            rate.append(float((trot.phase - before)[0] % 1.0) / dt)
        assert trot.v_ref[0, 0] > trot.p.fast_speed
        rates[option] = np.array(rate)
    np.testing.assert_allclose(rates["trot_omni"][5:], 1 / 0.5)
    np.testing.assert_allclose(rates["trot_omni_quick"][5:100], 1 / 0.5)  # below slow_speed
    np.testing.assert_allclose(rates["trot_omni_quick"][-10:], 1 / 0.4)


def test_swing_path_derivatives_go_the_short_way_round_the_ik_wrap():
    """A hip folded past pi (a collapsed robot's swing path) wraps its IK angle; the feed-forward's
    differences must not read that as a 2 pi step in one control step."""
    dt, speed = 0.0025, 2.0  # rad/s along the path
    q = np.full((1, 12), np.pi - 0.001)
    before, after = q - speed * dt, q + speed * dt
    after = (after + np.pi) % (2 * np.pi) - np.pi  # wrapped by the IK, as in leg_ik
    qd, qdd = joint_path_derivatives(q, before, after, dt)
    np.testing.assert_allclose(qd, speed, rtol=1e-6)
    np.testing.assert_allclose(qdd, 0.0, atol=1e-3)
    plain = np.zeros((1, 12))  # and away from the wrap, the plain central differences
    qd, qdd = joint_path_derivatives(plain, plain - 0.01, plain + 0.03, dt)
    np.testing.assert_allclose(qd, 0.04 / (2 * dt), rtol=1e-12)
    np.testing.assert_allclose(qdd, 0.02 / dt**2, rtol=1e-12)


def test_attitude_filter_follows_a_turning_body_and_averages_attitude_noise(rng):
    from gcpo_cli.control.attitude import AttitudeFilter
    from gcpo_cli.rotations import matrix_to_euler, quat_multiply, quat_to_matrix

    dt, tau = 0.0025, 0.1
    # a clean body turning at (0.6, -0.4, 0.3) rad/s about its own axes: the estimate integrates
    # the base rates as Euler-angle rates, so it follows without a low-pass filter's lag (which
    # would be tau x 0.6 rad/s = 0.06 rad in roll)
    omega = np.array([[0.6, -0.4, 0.3]])
    angle = np.linalg.norm(omega) * dt
    step = np.array([[*(np.sin(angle / 2) * omega[0] / np.linalg.norm(omega)), np.cos(angle / 2)]])
    turning, quat, worst = AttitudeFilter(1, dt, tau), np.array([[0.0, 0.0, 0.0, 1.0]]), 0.0
    for _ in range(500):
        rpy = matrix_to_euler(quat_to_matrix(quat))
        worst = max(worst, float(np.abs(turning(rpy, omega) - rpy)[0, :2].max()))
        quat = quat_multiply(quat, step)  # rotated about the body's own axes
    assert worst < 1e-4, worst
    # a still body under independent attitude noise: the stationary std of the exponential
    # mix, sigma sqrt(g / (2 - g)) with g = dt / tau, a ninth of the noise at these values
    sigma, still, estimates = 0.1, AttitudeFilter(1, dt, tau), []
    for t in range(10_000):
        noisy = np.array([[0.05, -0.02, 0.0]]) + sigma * rng.standard_normal((1, 3))
        estimate = still(noisy, np.zeros((1, 3)))
        if t > 400:
            estimates.append(estimate[0, :2])
    g = dt / tau
    np.testing.assert_allclose(np.std(estimates, axis=0), sigma * np.sqrt(g / (2 - g)), rtol=0.15)
    np.testing.assert_allclose(np.mean(estimates, axis=0), [0.05, -0.02], atol=0.01)
    # after a reset the first estimate is the measurement itself
    still.reset(np.array([0]))
    fresh = np.array([[0.3, 0.2, 1.0]])
    np.testing.assert_array_equal(still(fresh, np.zeros((1, 3))), fresh)
