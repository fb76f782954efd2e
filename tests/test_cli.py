"""The ``gcpo`` command line as a user runs it: real Hydra run directories, real files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parent.parent


def gcpo(*args: str, cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    """``gcpo <args>`` in ``cwd``; ``env``: variables set on top of this process's."""
    return subprocess.run(
        [sys.executable, "-m", "gcpo_cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env=None if env is None else {**os.environ, **env},
    )


def run_dirs(cwd: Path, stage: str) -> list[Path]:
    """Finished run directories (their summary beside the resolved config; evaluate's
    per-scenario folders hold a summary.json of their own)."""
    found = (cwd / "outputs" / stage).glob("**/summary.json")
    return sorted(p.parent for p in found if (p.parent / "resolved_config.yaml").exists())


def test_env_info_prints_layout_and_writes_summary(tmp_path):
    res = gcpo("env-info", "seed=3", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "Observation (109)" in res.stdout and "previous_actions" in res.stdout
    (out,) = run_dirs(tmp_path, "env-info")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["obs_dim"] == 109 and summary["seed"] == 3
    assert summary["cost_names"] == [
        "joint_speed",
        "joint_acceleration",
        "foot_region",
        "zmp",
        "foot_contacts",
    ]
    assert "seed: 3" in (out / "resolved_config.yaml").read_text()
    assert (out / "robot.urdf").read_text().startswith("<?xml")
    assert (out / ".hydra" / "overrides.yaml").exists()


def test_rollout_smoke_writes_trace_and_summary(tmp_path):
    res = gcpo("rollout", "debug=smoke", "randomization=paper", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(tmp_path, "rollout")
    summary = json.loads((out / "summary.json").read_text())
    trace = pd.read_parquet(out / "trace.parquet")
    steps = summary["steps_per_env"]
    assert len(trace) == steps * summary["num_envs"] == summary["env_steps"]
    assert {"base_height", "v_forward", "cost_zmp", "eta_fall"} <= set(trace.columns)
    assert summary["base_height_min_m"] > 0.2


def test_multirun_sweeps_seeds(tmp_path):
    res = gcpo("env-info", "-m", "seed=1,2", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    seeds = sorted(
        json.loads((d / "summary.json").read_text())["seed"] for d in run_dirs(tmp_path, "env-info")
    )
    assert seeds == [1, 2]
    assert all("multirun" in str(d) for d in run_dirs(tmp_path, "env-info"))


def test_cfg_job_prints_without_running(tmp_path):
    res = gcpo("rollout", "--cfg", "job", "rollout.num_envs=7", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "num_envs: 7" in res.stdout
    assert not (tmp_path / "outputs").exists()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("sim=nosuchsim",), "config group 'sim'"),
        (("randomization=nope",), "expected one of ['none', 'paper']"),
        (("sim.control_dt=-0.001",), "sim.control_dt"),
        (
            ("randomization=paper", "randomization.link_mass.range=[1.1,0.9]"),
            "randomization.link_mass.range",
        ),
        (("rollout.controller=replay", "rollout.targets_file=missing.parquet"), "missing.parquet"),
        (("rollout.num_envs=0",), "rollout.num_envs"),
        (("no_such_key=1",), "no_such_key"),
        (("-m", "sim.control_dt=0.0025,-1"), "sim.control_dt"),
        (("actuator=net",), "fit one with 'gcpo fit-actuator fit_actuator.name=anydrive'"),
        (("actuator=sea", "actuator.max_speed=5.0"), "actuator.full_torque_speed"),
        (("fit-actuator", "fit_actuator.logs=nolog.csv"), "no drive log at 'nolog.csv'"),
        (("fit-actuator", "fit_actuator.network.hidden=[32,0]"), "fit_actuator.network.hidden"),
        (("fit-actuator", "actuator=net"), "actuator.path"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, needle):
    stage = "rollout"
    if args[0] == "fit-actuator":
        stage, args = args[0], args[1:]
    res = gcpo(stage, *args, cwd=tmp_path)
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip() and "pybullet build" not in ln]
    assert len(lines) == 1 and lines[0].startswith("gcpo: error:") and needle in lines[0], lines
    assert "Traceback" not in res.stderr
    assert not run_dirs(tmp_path, stage)
    assert not (tmp_path / "data").exists()


def test_replay_targets_from_csv(tmp_path):
    from gcpo_cli.env.factory import env_config
    from gcpo_cli.hydra_configs import compose
    from gcpo_cli.robot import JOINT_NAMES

    q0 = env_config(compose("env_info")).robot.nominal_q
    pd.DataFrame([q0] * 50, columns=list(JOINT_NAMES)).to_csv(tmp_path / "t.csv", index=False)
    res = gcpo(
        "rollout",
        "debug=smoke",
        "rollout.controller=replay",
        f"rollout.targets_file={tmp_path / 't.csv'}",
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    pd.DataFrame({"LF_HAA": [0.0]}).to_csv(tmp_path / "bad.csv", index=False)
    res = gcpo(
        "rollout",
        "rollout.controller=replay",
        f"rollout.targets_file={tmp_path / 'bad.csv'}",
        cwd=tmp_path,
    )
    assert res.returncode == 2 and "lacks columns" in res.stderr


def test_wheel_carries_the_configs(tmp_path):
    """Installed as a wheel, the package must find its configs without the repository."""
    build = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(tmp_path),
            str(REPO),
        ],
        capture_output=True,
        text=True,
    )
    if build.returncode != 0:
        build = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(tmp_path), str(REPO)],
            capture_output=True,
            text=True,
        )
    assert build.returncode == 0, build.stderr
    (wheel,) = tmp_path.glob("gcpo-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        zf.extractall(site)
    assert "gcpo_cli/conf/rollout.yaml" in names and "gcpo_cli/conf/robot/anymal.yaml" in names
    code = (
        "import gcpo_cli.hydra_configs as c; print(c.config_dir()); "
        "print(c.compose('rollout')['rollout']['controller'])"
    )
    res = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"},
    )
    assert res.returncode == 0, res.stderr
    assert str(site / "gcpo_cli" / "conf") in res.stdout and "stand" in res.stdout
