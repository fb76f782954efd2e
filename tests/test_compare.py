"""gcpo compare-sims: the forward-sprint task, the gait summary, the drive variants, the stage."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import actuator_config, make_batch, sea_params
from test_cli import gcpo, run_dirs

from gcpo_cli.actuator.analytic import SeaDrive
from gcpo_cli.actuator.factory import make_actuator, stance_gravity_torque
from gcpo_cli.compare.gait import gait_summary
from gcpo_cli.compare.task import ForwardSprint, forward_reward, state_names
from gcpo_cli.env.layout import obs_names
from gcpo_cli.rl.checkpoint import load_checkpoint, policy_from_checkpoint
from gcpo_cli.robot import JOINT_NAMES


def test_state_is_the_papers_34_entries_in_order():
    names = state_names()
    assert len(names) == 34
    assert names[:10] == obs_names()[:10]  # height, roll/pitch/yaw, base twist
    assert names[10:22] == [f"joint_position_{j}" for j in JOINT_NAMES]
    assert names[22:] == [f"joint_velocity_t-0_{j}" for j in JOINT_NAMES]


def test_reward_is_the_formula_on_a_crafted_state():
    torque = np.zeros((2, 12))
    torque[0, 4], torque[1] = 10.0, 2.0
    terms = forward_reward(np.array([1.5, -0.2]), torque)
    reward = terms["forward_velocity"] + terms["torque"]
    np.testing.assert_allclose(reward, [0.3 * 1.5 - 4e-5 * 100.0, 0.3 * -0.2 - 4e-5 * 48.0])


def test_wrapper_slices_the_observation_and_scores_the_step():
    inner = make_batch(2, ("actuator=pd", "task=sprint"))
    env = ForwardSprint(inner)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (2, 34) and env.single_observation_space.shape == (34,)
    full = inner._observe(None)
    np.testing.assert_array_equal(obs, full[:, env.index])
    obs, reward, _, _, info = env.step(np.tile(inner.cfg.robot.nominal_q, (2, 1)))
    expected = 0.3 * info["base_twist"][:, 0] - 4e-5 * (info["torque"] ** 2).sum(axis=1)
    np.testing.assert_allclose(reward, expected, rtol=1e-5)
    assert (np.abs(info["torque"]).sum(axis=1) > 1).all()  # the torque term is not idle
    env.close()


def test_gait_summary_counts_duty_touchdowns_and_still_legs():
    steps, dt = 400, 0.0025
    t = np.arange(steps)
    contacts = np.ones((steps, 1, 4), dtype=bool)
    contacts[:, 0, 2] = (t // 50) % 2 == 0  # LH: 50 steps down, 50 up: duty 0.5, 4 touchdowns
    qd = np.zeros((steps, 1, 12))
    qd[:, 0, 6:9] = 2.0 * np.sin(t / 10)[:, None]  # LH moves; the others are held still
    trace = {
        "v_forward": np.full((steps, 1), 0.4),
        "contacts": contacts,
        "joint_velocity": qd,
        "fell": np.zeros((steps, 1), dtype=bool),
    }
    g = gait_summary(trace, dt, used_joint_speed=0.5)
    assert g["legs"]["LH"]["duty_factor"] == 0.5 and g["legs"]["LF"]["duty_factor"] == 1.0
    assert g["legs"]["LH"]["touchdowns_per_s"] == pytest.approx(3 / (steps * dt))
    assert g["legs_used"] == ["LH"] and g["mean_forward_speed"] == pytest.approx(0.4)


def test_stance_gravity_torque_holds_the_standing_robot():
    """The feed-forward torque alone (no PD) keeps a settled robot up; no torque drops it."""
    env = make_batch(1, ("actuator=pd", "task.initial_joint_noise=0.0"), autoreset=False)
    nominal = env.cfg.robot.nominal_q[None]
    drop = {}
    for name, tau in (("ff", stance_gravity_torque(env.cfg.robot)), ("none", np.zeros(12))):
        env.reset(seed=0)
        for _ in range(400):
            env.step(nominal)
        height = env.state.base_pos[0, 2]
        for _ in range(40):  # 0.1 s of the constant torque only
            state = env.sim.step(tau[None])
        drop[name] = height - state.base_pos[0, 2]
    env.close()
    assert abs(drop["ff"]) < 0.003 and drop["none"] > 0.02


def _settled_torque(drive, qd: float = 0.0) -> np.ndarray:
    """The drive's torque at q = q* once its bandwidth lag has settled."""
    q, dt = np.zeros((1, 12)), np.full(1, 0.0025)
    drive.reset(np.arange(1), q)
    for _ in range(200):
        tau = drive(q, q, np.full((1, 12), qd), dt)
    return tau


def test_drive_feedforward_and_damping_variants():
    robot = make_batch(1).cfg.robot
    fed = actuator_config("sea", feedforward_gravity=0.5)
    with_ff = _settled_torque(make_actuator(fed, 1, robot))
    plain = _settled_torque(make_actuator(actuator_config("sea"), 1, robot))
    np.testing.assert_allclose(with_ff - plain, 0.5 * stance_gravity_torque(robot)[None], atol=1e-6)
    damped = _settled_torque(SeaDrive(sea_params(kd=4.0), 1), qd=0.5)
    moving = _settled_torque(SeaDrive(sea_params(kd=1.0), 1), qd=0.5)
    np.testing.assert_allclose(damped - moving, -3.0 * 0.5, atol=1e-6)  # -(4 - 1) qd


def test_compare_sims_smoke_writes_both_tables(tmp_path):
    res = gcpo("compare-sims", "debug=smoke", "seed=2", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(tmp_path, "compare-sims")
    summary = json.loads((out / "summary.json").read_text())
    runs = {(r["sim"], r["actuator"]) for r in summary["runs"]}
    assert runs == {(s, a) for s in ("pybullet", "mujoco") for a in ("pd", "sea")}
    sims = pd.read_csv(out / "sims.csv")
    assert list(sims.columns) == [
        "measure",
        "pybullet (pd)",
        "mujoco (pd)",
        "paper RaiSim",
        "paper PyBullet",
        "paper MuJoCo",
    ]
    time_row = sims[sims["measure"].str.startswith("training time for 10 M")].iloc[0]
    assert float(time_row["paper PyBullet"]) == pytest.approx(2043.9825)
    basis = sims[sims["measure"] == "training time basis"].iloc[0]
    assert basis["pybullet (pd)"].startswith("extrapolated from 128 steps")
    for r in summary["runs"]:  # the extrapolation is the measured rate, scaled
        assert r["time_paper_steps_s"] == pytest.approx(1e7 / r["steps_per_s"])
        assert r["steps_per_s"] == pytest.approx(r["env_steps"] / r["train_s"])
    actuators = pd.read_csv(out / "actuators.csv")
    assert len(actuators) == 4 and {"duty_factor", "legs_used"} <= set(actuators.columns)
    curves = pd.read_csv(out / "curves.csv")
    assert len(curves) == 4 and curves["discounted_return"].notna().all()
    run = out / "runs" / "mujoco-sea"
    assert len(pd.read_csv(run / "metrics.csv")) == 1
    payload = load_checkpoint(run / "policy.pt")
    assert payload["info"]["obs_layout"] == state_names()
    policy = policy_from_checkpoint(payload)
    assert policy.mean(torch.zeros(1, 34)).shape == (1, 12)
    assert json.loads((run / "gait.json").read_text())["legs"].keys() == {"LF", "RF", "LH", "RH"}
    assert "seed: 2" in (out / "resolved_config.yaml").read_text()
    res = gcpo("plot", "sims", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    bars = json.loads((out / "plots" / "sims.json").read_text())["bars"]
    assert len(bars) == 5 and bars[-1]["seconds"] == pytest.approx(1820.8244)


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("compare.sims=[pybullet,raisim]", "compare.sims: no sim config 'raisim'"),
        ("compare.actuators=[pd,pd]", "compare.actuators"),
        ("compare.sims_table_actuator=net", "compare.sims_table_actuator"),
        ("algo=gcpo", "algo.name"),
        ("compare.iterations=0", "compare.iterations"),
    ],
)
def test_compare_sims_bad_input(tmp_path, override, named):
    res = gcpo("compare-sims", "debug=smoke", override, cwd=tmp_path)
    assert res.returncode == 2
    assert named in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "outputs").exists()
