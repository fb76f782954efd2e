"""Actuator models: the drive model's laws, the network fit, save/load and the log checks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import actuator_config, configured, make_batch, sea_params

from gcpo_cli.actuator.analytic import SeaDrive, SeaParams
from gcpo_cli.actuator.factory import make_actuator
from gcpo_cli.actuator.fit import TrainParams, fit, predict, rmse, samples, split_blocks
from gcpo_cli.actuator.logs import DriveSegment, read_log, segment_series, write_log
from gcpo_cli.actuator.network import HISTORY, ActuatorNet, load, save
from gcpo_cli.errors import GcpoError
from gcpo_cli.robot import JOINT_NAMES

DT = 0.0025


def drive(params: SeaParams, target, q, qd, steps: int) -> np.ndarray:
    sea = SeaDrive(params, len(q))
    sea.reset(np.arange(len(q)), q)
    for _ in range(steps):
        tau = sea(target, q, qd, np.full(len(q), DT))
    return tau


def test_sea_steady_state_is_the_pd_law_inside_the_limits(rng):
    p = sea_params()
    q = rng.uniform(-0.5, 0.5, (3, 12))
    target = q + rng.uniform(-0.5, 0.5, (3, 12))  # |kp e| <= 24 Nm, inside 40 Nm
    tau = drive(p, target, q, np.zeros((3, 12)), 400)
    np.testing.assert_allclose(tau, p.kp * (target - q), atol=1e-6)


def test_sea_delays_the_target_and_lags_the_torque():
    p = sea_params()
    sea = SeaDrive(p, 1)
    q = np.zeros((1, 12))
    sea.reset(np.arange(1), q)
    outs = [sea(q + 0.1, q, q, np.full(1, DT))[0, 0] for _ in range(p.delay_steps + 3)]
    assert np.allclose(outs[: p.delay_steps], 0.0)
    rising = outs[p.delay_steps :]
    assert 0 < rising[0] < rising[1] < rising[2] < p.kp * 0.1


def test_sea_saturates_at_the_speed_dependent_limit():
    p = sea_params(coulomb_friction=0.0, viscous_friction=0.0)
    q = np.zeros((1, 12))
    for speed in (0.0, 5.0, 9.0, 11.0, 13.0):
        qd = np.full((1, 12), speed)
        tau = drive(p, q + 3.0 + p.kd * speed / p.kp, q, qd, 200)  # asks for ~144 Nm
        falloff = np.clip((p.max_speed - speed) / (p.max_speed - p.full_torque_speed), 0, 1)
        np.testing.assert_allclose(tau, p.peak_torque * falloff, atol=1e-9)
    # braking (torque against the motion) keeps the peak torque
    tau = drive(p, q - 3.0, q, np.full((1, 12), 11.0), 200)
    np.testing.assert_allclose(tau, -p.peak_torque, atol=1e-9)
    # friction takes its share of what reaches the joint
    f = sea_params()
    tau = drive(f, q + 3.0, q, np.full((1, 12), 9.0), 200)
    expected = (
        f.peak_torque * (f.max_speed - 9.0) / 4.5 - f.coulomb_friction - f.viscous_friction * 9
    )
    np.testing.assert_allclose(tau, expected, atol=1e-6)


def synthetic_segments(rng, n_seg: int = 4, steps: int = 1200) -> list[DriveSegment]:
    """Random motions with a known torque law that needs the history: 20 tanh(4 e_t) + 6 e_{t-3}
    - 0.8 v_{t-6}."""
    out = []
    for _ in range(n_seg):
        e = np.cumsum(rng.normal(0, 0.02, (steps, 12)), axis=0)
        v = np.cumsum(rng.normal(0, 0.3, (steps, 12)), axis=0)
        tau = np.zeros((steps, 12))
        tau[6:] = 20 * np.tanh(4 * e[6:]) + 6 * e[3:-3] - 0.8 * v[:-6]
        position = rng.normal(0, 0.1, (steps, 12))
        out.append(DriveSegment(position + e, position, v, tau))
    return out


def test_fit_drives_validation_error_down_on_a_known_law(rng):
    rows = samples(segment_series(synthetic_segments(rng), DT), spacing=3, block_s=200 * DT)
    assert rows.x.shape[1] == 2 * HISTORY and len(rows.x) == len(rows.y)
    val = split_blocks(rows.block, 0.25, seed=0)
    assert not set(rows.block[val]) & set(rows.block[~val])  # whole blocks on one side
    result = fit(
        [32, 32],
        rows.x[~val],
        rows.y[~val],
        rows.x[val],
        rows.y[val],
        configured(
            TrainParams,
            "fit_actuator",
            "fit_actuator.train",
            epochs=30,
            batch_size=1024,
            lr=3e-3,
            patience=5,
        ),
        seed=0,
    )
    spread = rows.y[val].std()
    final = rmse(predict(result.net, rows.x[val]), rows.y[val])
    assert final == pytest.approx(min(result.val_rmse))
    assert final < 0.05 * spread < result.val_rmse[0] * 5
    assert final < 0.5 * result.val_rmse[0]


def test_samples_use_the_history_of_their_own_block(rng):
    seg = synthetic_segments(rng, 1, 40)[0]
    rows = samples(segment_series([seg], DT), spacing=3, block_s=10 * DT)
    assert rows.step.min() == 6 and set(rows.step % 10) == {6, 7, 8, 9}
    r = np.flatnonzero((rows.step == 17) & (rows.joint == 5))[0]
    err = seg.desired_position - seg.position
    np.testing.assert_allclose(
        rows.x[r],
        [
            err[17, 5],
            err[14, 5],
            err[11, 5],
            seg.velocity[17, 5],
            seg.velocity[14, 5],
            seg.velocity[11, 5],
        ],
    )
    assert rows.y[r] == seg.torque[17, 5]


def test_saved_network_reloads_and_matches_its_torchscript_copy(tmp_path, rng):
    net = ActuatorNet([32, 32, 32])
    net.set_normaliser(rng.normal(0, 2, (100, 6)), rng.normal(0, 10, 100))
    ts_path = save(net, tmp_path / "drive.pt", spacing=3, meta={"note": "test"})
    payload = torch.load(tmp_path / "drive.pt", weights_only=True)
    assert payload["hidden"] == [32, 32, 32] and payload["spacing"] == 3
    again, spacing, meta = load(tmp_path / "drive.pt")
    scripted = torch.jit.load(str(ts_path))
    x = torch.as_tensor(rng.normal(0, 1, (500, 6)), dtype=torch.float32)
    with torch.inference_mode():
        assert torch.equal(net(x), again(x)) and torch.equal(again(x), scripted(x))
    assert spacing == 3 and meta == {"note": "test"}
    assert torch.equal(again.in_std, net.in_std)  # the normaliser travels with the weights


def test_env_runs_the_network_on_its_input_history(tmp_path, rng):
    net = ActuatorNet([16])
    net.set_normaliser(rng.normal(0, 0.1, (100, 6)), rng.normal(0, 10, 100))
    save(net, tmp_path / "drive.pt", spacing=2, meta={})
    env = make_batch(2, ("actuator=net", f"actuator.path={tmp_path / 'drive.pt'}"), autoreset=False)
    env.reset(seed=0)
    errors, velocities = [], []
    for t in range(6):
        q, qd = env.state.q.copy(), env.state.qd.copy()
        _, _, _, _, info = env.step(env.cfg.robot.nominal_q + 0.05 * np.sin(t) * np.ones((2, 12)))
        errors.append(info["joint_target"] - q)
        velocities.append(qd)
    x = np.concatenate(
        [
            np.stack([errors[5], errors[3], errors[1]], -1),
            np.stack([velocities[5], velocities[3], velocities[1]], -1),
        ],
        -1,
    )
    with torch.inference_mode():
        expected = (
            net(torch.as_tensor(x.reshape(-1, 6), dtype=torch.float32)).numpy().reshape(2, 12)
        )
    np.testing.assert_allclose(info["torque"], np.clip(expected, -35, 35), rtol=1e-5, atol=1e-5)


def test_a_gain_scale_row_per_instance_weakens_only_that_instance(tmp_path, rng):
    """position_gain_scale as one row per instance of the whole batch (gen-reference's weak
    drives): a worker's instances take their own rows; a 12-factor list is every row."""
    net = ActuatorNet([16])
    net.set_normaliser(rng.normal(0, 0.1, (100, 6)), rng.normal(0, 10, 100))
    save(net, tmp_path / "drive.pt", spacing=2, meta={})
    rows = np.ones((3, 12))
    rows[1, 4] = 0.5  # the batch's instance 1: this worker's first
    kinds = (
        actuator_config("pd", kd=0.0),
        actuator_config("sea", kd=0.0),
        actuator_config("net", path=str(tmp_path / "drive.pt")),
    )
    q, target = np.zeros((2, 12)), np.full((2, 12), 0.1)

    def torques(act, **kw):
        drives = make_actuator(act, 2, **kw)
        drives.reset(np.arange(2), q)
        for _ in range(5):  # the sea drive's delay and lag
            tau = drives(target, q, q, np.full(2, DT))
        return tau

    for kind in kinds:
        full = torques(kind)
        weak = torques({**kind, "position_gain_scale": rows.tolist()}, rows=slice(1, 3))
        others = np.arange(12) != 4
        np.testing.assert_array_equal(weak[0, others], full[0, others])
        np.testing.assert_array_equal(weak[1], full[1])
        assert abs(weak[0, 4]) < 0.9 * abs(full[0, 4]), kind["type"]
        if kind["type"] != "net":  # the analytic drives: exactly half the proportional torque
            np.testing.assert_allclose(weak[0, 4], 0.5 * full[0, 4], rtol=1e-6)
        one = torques({**kind, "position_gain_scale": rows[1].tolist()})  # every instance
        np.testing.assert_array_equal(one[1], weak[0])
    with pytest.raises(GcpoError, match="position_gain_scale"):
        make_actuator({**kinds[0], "position_gain_scale": rows.tolist()}, 2, rows=slice(2, 4))
    with pytest.raises(GcpoError, match="a row of 12 per environment"):
        make_actuator({**kinds[0], "position_gain_scale": [[1.0] * 12, [1.0] * 11]}, 2)


def write_csv(path, rows: dict) -> None:
    pd.DataFrame(rows).to_csv(path, index=False)


def good_log(steps: int = 20, dt: float = DT) -> dict:
    t = np.repeat(np.arange(steps) * dt, 12)
    return {
        "time_s": t,
        "joint": np.tile(JOINT_NAMES, steps),
        "desired_position": np.sin(t),
        "position": np.sin(t) * 0.9,
        "velocity": np.cos(t),
        "torque": np.sin(t) * 3,
    }


def test_log_round_trip_and_resampling(tmp_path, rng):
    segs = synthetic_segments(rng, 2, 50)
    write_log(tmp_path / "log.parquet", segs, DT)
    again = read_log(tmp_path / "log.parquet", DT)
    assert len(again) == 24 and {s.source for s in again} == {0, 1}
    (knee,) = [s for s in again if s.source == 1 and s.joint == 8]
    np.testing.assert_allclose(knee.torque, segs[1].torque[:, 8])
    write_csv(tmp_path / "slow.csv", good_log(steps=11, dt=2 * DT))  # 200 Hz, 0.05 s
    series = read_log(tmp_path / "slow.csv", DT, rate_hz=200)
    assert len(series) == 12 and {len(s) for s in series} == {21}
    np.testing.assert_allclose(series[0].velocity, np.cos(np.arange(21) * DT), atol=1e-5)


@pytest.mark.parametrize(
    ("break_it", "message"),
    [
        (lambda r: r.pop("torque"), "missing column(s) torque"),
        (lambda r: r["velocity"].__setitem__(30, np.nan), "row 31, column 'velocity'"),
        (lambda r: r["time_s"].__setitem__(36, 0.0), "row 37, column 'time_s': time does not"),
        (
            lambda r: r["time_s"].__setitem__(slice(120, None), r["time_s"][120:] + 0.001),
            "row 121, column 'time_s': mixed rates",
        ),
        (lambda r: r["joint"].__setitem__(5, "LF_KNEE"), "row 6, column 'joint'"),
    ],
)
def test_bad_logs_name_the_file_row_and_column(tmp_path, break_it, message):
    rows = good_log()
    rows["joint"] = rows["joint"].astype(object)
    break_it(rows)
    write_csv(tmp_path / "bad.csv", rows)
    with pytest.raises(GcpoError, match="bad.csv") as err:
        read_log(tmp_path / "bad.csv", DT)
    assert message in str(err.value)
