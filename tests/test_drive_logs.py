"""Real drive logs as users have them: one drive on a test bench, a few joints each at its own
rate and instants, several files; fitted with ``gcpo fit-actuator`` and run in the environment."""

from __future__ import annotations

import json
import re
import subprocess

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import configured, sea_params
from test_cli import REPO, gcpo, run_dirs

from gcpo_cli.actuator.analytic import SeaDrive
from gcpo_cli.actuator.fit import (
    TrainParams,
    blocked_samples,
    fit,
    predict,
    rmse,
    samples,
    split_blocks,
)
from gcpo_cli.actuator.logs import read_log, read_logs
from gcpo_cli.errors import GcpoError
from gcpo_cli.hydra_configs import compose
from gcpo_cli.robot import JOINT_NAMES
from gcpo_cli.stages.drive_data import CollectParams, excitation

DT = 0.0025  # the control step
SUBSTEPS = 4  # the bench is integrated (and can be sampled) at DT / SUBSTEPS
INERTIA, DAMPING, LOAD = 0.05, 0.5, 5.0  # kg m^2, Nm s/rad, Nm (a pendulum-like load)


def bench(seconds: float, seed: int = 0) -> dict[str, np.ndarray]:
    """The analytic drive (conf/actuator/sea.yaml) turning an inertia on a test bench, every
    joint excited by the collection's random steps and chirps; (N, 12) signals at the substep
    rate, the drive's torque held over each control step as in the environment."""
    rng = np.random.default_rng(seed)
    steps = int(seconds / DT)
    params = configured(CollectParams, "fit_actuator", "fit_actuator.collect")
    target = excitation(rng, steps, 1, DT, params)[:, 0]  # (steps, 12)
    drive = SeaDrive(sea_params(), 1)
    q, qd = np.zeros((1, 12)), np.zeros((1, 12))
    drive.reset(np.arange(1), q)
    h = DT / SUBSTEPS
    out = {k: np.zeros((steps * SUBSTEPS, 12)) for k in ("target", "q", "qd", "tau")}
    for t in range(steps):
        tau = drive(target[t][None], q, qd, np.full(1, DT))
        for k in range(SUBSTEPS):
            i = t * SUBSTEPS + k
            out["target"][i], out["q"][i], out["qd"][i], out["tau"][i] = target[t], q, qd, tau
            qd = qd + h * (tau - DAMPING * qd - LOAD * np.sin(q)) / INERTIA
            q = q + h * qd
    out["time"] = np.arange(steps * SUBSTEPS) * h
    return out


def joint_rows(data: dict, joint: str, every: int, offset: int, start_s: float = 0.0):
    """One joint's rows in the documented format, sampled every ``every`` substeps from
    ``offset`` (every=4: 400 Hz; 2: 800 Hz)."""
    j = JOINT_NAMES.index(joint)
    i = np.arange(offset, len(data["time"]), every)
    return pd.DataFrame(
        {
            "time_s": start_s + data["time"][i],
            "joint": joint,
            "desired_position": data["target"][i, j],
            "position": data["q"][i, j],
            "velocity": data["qd"][i, j],
            "torque": data["tau"][i, j],
        }
    )


def fast_fit(batch_size: int, epochs: int) -> tuple[str, ...]:
    """Fewer, larger steps than the defaults: seconds on a busy 2-core machine."""
    keys = {"epochs": epochs, "batch_size": batch_size, "lr": 3e-3, "patience": epochs}
    return tuple(f"fit_actuator.train.{k}={v}" for k, v in keys.items())


def readme_one_liner() -> str:
    """The README's conversion of a bench CSV (run as the README shows it)."""
    text = (REPO / "README.md").read_text()
    (line,) = re.findall(r"^python -c \"import pandas as pd;.*\"$", text, flags=re.M)
    return line


def test_one_joint_bench_log_fits_and_the_environment_runs_on_it(tmp_path):
    rows = joint_rows(bench(20.0), "LH_KFE", every=SUBSTEPS, offset=0, start_s=3.2)
    names = {"time_s": "t", "desired_position": "q_ref", "position": "q", "velocity": "dq"}
    rows.drop(columns="joint").rename(columns={**names, "torque": "tau"}).to_csv(
        tmp_path / "bench.csv", index=False
    )
    res = subprocess.run(readme_one_liner(), shell=True, cwd=tmp_path, capture_output=True)
    assert res.returncode == 0, res.stderr
    args = ("fit_actuator.logs=lh_kfe.csv", "fit_actuator.name=bench", *fast_fit(512, 20))
    res = gcpo("fit-actuator", *args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(tmp_path, "fit-actuator")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["joints"] == ["LH_KFE"] and summary["data"] == ["lh_kfe.csv"]
    assert "val_rmse_per_joint_nm" not in summary  # one joint: the totals are its figures
    rmse = summary["rmse_nm"]
    assert rmse["network"]["val"] < 0.5 * rmse["ideal_pd"]["val"], rmse
    assert summary["split"]["blocks"]["val"] >= 1 and summary["split"]["block_s"] == 2.0
    sidecar = json.loads((tmp_path / "data" / "actuator" / "bench.json").read_text())
    assert sidecar["joints"] == ["LH_KFE"]
    payload = torch.load(tmp_path / "data" / "actuator" / "bench.pt", weights_only=True)
    assert payload["meta"]["joints"] == ["LH_KFE"]
    net = ("actuator=net", "actuator.path=data/actuator/bench.pt")
    res = gcpo("rollout", "debug=smoke", *net, cwd=tmp_path)
    assert res.returncode == 0, res.stderr


def test_three_joints_at_their_own_instants_and_a_second_file_fit(tmp_path):
    data = bench(16.0, seed=1)
    three = pd.concat(
        [
            joint_rows(data, "LF_HFE", every=4, offset=0),  # 400 Hz, the control instants
            joint_rows(data, "RF_KFE", every=4, offset=2),  # 400 Hz, 1.25 ms later
            joint_rows(data, "LH_HAA", every=2, offset=1),  # 800 Hz, resampled to 400
        ]
    )
    three.to_csv(tmp_path / "three.csv", index=False)
    joint_rows(bench(6.0, seed=2), "RH_KFE", every=4, offset=0).to_parquet(
        tmp_path / "more.parquet"
    )
    res = gcpo(
        "fit-actuator",
        "fit_actuator.logs=[three.csv,more.parquet]",
        *fast_fit(1024, 15),
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(tmp_path, "fit-actuator")
    summary = json.loads((out / "summary.json").read_text())
    joints = ["LF_HFE", "RF_KFE", "LH_HAA", "RH_KFE"]
    assert summary["joints"] == joints and summary["segments"] == 2
    assert summary["data"] == ["three.csv", "more.parquet"]
    per_joint = summary["val_rmse_per_joint_nm"]
    assert list(per_joint) == joints
    held = [j for j in joints if per_joint[j]["samples"]]
    assert held and sum(per_joint[j]["samples"] for j in joints) == summary["samples"]["val"]
    for j in held:
        assert per_joint[j]["network"] < per_joint[j]["ideal_pd"], (j, per_joint[j])
    rmse = summary["rmse_nm"]
    assert rmse["network"]["val"] < 0.5 * rmse["ideal_pd"]["val"], rmse
    held_out = pd.read_parquet(out / "validation.parquet")
    assert set(held_out["joint"]) == set(held)


def test_the_split_keeps_each_time_window_on_one_side_for_every_joint(tmp_path):
    data = bench(12.0, seed=3)
    pd.concat(
        [
            joint_rows(data, "LF_HFE", every=4, offset=0),
            joint_rows(data, "RF_KFE", every=4, offset=3),
            joint_rows(data, "LH_HAA", every=2, offset=1),
        ]
    ).to_csv(tmp_path / "three.csv", index=False)
    series = read_log(tmp_path / "three.csv", DT)
    assert sorted(s.joint for s in series) == [1, 5, 6] and {len(s) for s in series} == {4800}
    rows = samples(series, spacing=3, block_s=1.0)
    val = split_blocks(rows.block, 0.2, seed=0)
    window = 6 * DT  # a row's input history
    train_times = np.sort(rows.time[~val])
    v = rows.time[val]
    # no training row of any joint shares an instant of its history with a validation row
    near = np.searchsorted(train_times, v + window, "right") - np.searchsorted(
        train_times, v - window, "left"
    )
    assert val.any() and (~val).any() and not near.any()


def test_a_short_single_joint_log_gets_shorter_blocks_and_a_too_short_one_an_error(tmp_path):
    data = bench(3.0, seed=4)
    joint_rows(data, "LH_KFE", every=4, offset=0).to_csv(tmp_path / "short.csv", index=False)
    series = read_logs([str(tmp_path / "short.csv")], DT)
    rows, block_s = blocked_samples(series, spacing=3, block_s=2.0, min_blocks=5, dt=DT)
    assert block_s == 0.5 and len(np.unique(rows.block)) == 6
    joint_rows(data, "LH_KFE", every=4, offset=0).iloc[:40].to_csv(
        tmp_path / "tiny.csv", index=False
    )
    tiny = read_logs([str(tmp_path / "tiny.csv")], DT)
    with pytest.raises(GcpoError, match="holds 1 time block of 0.125 s"):
        blocked_samples(tiny, spacing=3, block_s=2.0, min_blocks=5, dt=DT)


def test_a_short_single_joint_log_fits_with_the_default_training(tmp_path):
    """Issue 22's case, 5.7 s of one drive at 400 Hz (about 2,000 rows, one default batch): the
    batches shrink so that an epoch is still ``min_batches`` steps, and the fit beats the ideal
    PD on both sides of the split (with one batch an epoch it stopped after 47 steps, at 4.3 Nm
    on its own training data against the PD's 2.8)."""
    joint_rows(bench(5.7), "LH_KFE", every=4, offset=0).to_csv(tmp_path / "one.csv", index=False)
    rows, _ = blocked_samples(read_logs([str(tmp_path / "one.csv")], DT), 3, 2.0, 5, DT)
    val = split_blocks(rows.block, 0.2, seed=0)
    params = configured(TrainParams, "fit_actuator", "fit_actuator.train")
    assert params.batch_for(int((~val).sum())) < params.batch_size
    result = fit([32, 32, 32], rows.x[~val], rows.y[~val], rows.x[val], rows.y[val], params, 0)
    b = compose("fit_actuator").fit_actuator.baseline  # the ideal PD the stage compares with
    ideal = np.clip(
        b.kp * (rows.desired_position - rows.position) - b.kd * rows.velocity,
        -b.torque_limit,
        b.torque_limit,
    )
    for side in (~val, val):
        network = rmse(predict(result.net, rows.x[side]), rows.y[side])
        assert network < 0.5 * rmse(ideal[side], rows.y[side]), int(side.sum())


def test_joints_with_their_own_rates_are_each_checked_for_mixed_rates(tmp_path):
    data = bench(1.0, seed=5)
    log = pd.concat(
        [joint_rows(data, "LF_HFE", every=4, offset=0), joint_rows(data, "RF_KFE", 2, 0)],
        ignore_index=True,
    )
    log.loc[500, "time_s"] += 0.0003  # an RF_KFE sample off its 800 Hz grid
    log.to_csv(tmp_path / "mixed.csv", index=False)
    with pytest.raises(GcpoError, match=r"row 501, column 'time_s': mixed rates.*RF_KFE runs at"):
        read_log(tmp_path / "mixed.csv", DT)
