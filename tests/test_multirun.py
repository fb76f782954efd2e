"""Seeds as Hydra multiruns on real launchers: joblib (local processes) and submitit_local (the
SLURM launcher's code path, run locally); and a job that restarts in its own run directory."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from test_cli import gcpo

from tests.conftest import default_sigint

TRAIN = ("train", "debug=smoke", "algo=ppo", "actuator=pd", "train.checkpoint_every=1")


def sweep_runs(cwd: Path, stage: str) -> dict[int, Path]:
    found = (cwd / "outputs" / stage / "multirun").glob("*/*/*/summary.json")
    return {json.loads(p.read_text())["seed"]: p.parent for p in found}


def metrics(run: Path) -> pd.DataFrame:
    timings = ["wall_s", "steps_per_s", "collect_s", "update_s", "eval_s"]
    frame = pd.read_csv(run / "metrics.csv")
    return frame.drop(columns=[c for c in timings if c in frame])


@pytest.mark.parametrize(
    "launcher",
    [("hydra/launcher=joblib", "hydra.launcher.n_jobs=2"), ("hydra/launcher=submitit_local",)],
)
def test_two_seed_sweep_on_a_launcher(tmp_path, launcher):
    """A shrunk rollout per seed (randomisation on, so the seeds show in the traces)."""
    args = ("-m", "debug=smoke", "randomization=paper", "seed=1,2", *launcher)
    res = gcpo("rollout", *args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    runs = sweep_runs(tmp_path, "rollout")
    assert sorted(runs) == [1, 2]
    for seed, run in runs.items():
        assert f"seed: {seed}" in (run / "resolved_config.yaml").read_text()
    first, second = (pd.read_parquet(runs[s] / "trace.parquet") for s in (1, 2))
    assert len(first) == len(second) > 0
    assert not first["base_height"].equals(second["base_height"])  # the seeds really differ


def test_resume_own_continues_in_the_same_run_directory(tmp_path):
    """What a requeued SLURM job does: the same command in the same run directory."""
    full = tmp_path / "full"
    long = ("algo.schedule.outer_iterations=30", "train.eval.every=0")  # still going at the signal
    res = gcpo(*TRAIN, *long, "seed=4", f"hydra.run.dir={full}", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    job = tmp_path / "job"
    args = [*TRAIN, *long, "seed=4", "resume=own", f"hydra.run.dir={job}"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "gcpo_cli", *args],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    for line in proc.stdout:
        if line.startswith("[3/"):
            proc.send_signal(signal.SIGINT)  # pre-empted
            break
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    cut = len(pd.read_csv(job / "metrics.csv"))
    assert cut < len(pd.read_csv(full / "metrics.csv"))
    res = gcpo(*args, cwd=tmp_path)  # requeued
    assert res.returncode == 0, res.stderr
    # the finished steps are kept as they were, the plan is finished (with fresh episodes from
    # the cut on: simulator states are not checkpointed)
    resumed, reference = metrics(job), metrics(full)
    pd.testing.assert_frame_equal(resumed.iloc[:cut], reference.iloc[:cut])
    assert resumed["plan_index"].tolist() == reference["plan_index"].tolist()
    assert f"resume: {job}" in (job / "resolved_config.yaml").read_text()


def test_slurm_launcher_config_composes(tmp_path):
    res = gcpo("env-info", "hydra/launcher=slurm", "--cfg", "hydra", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "SlurmLauncher" in res.stdout and "max_num_timeout: 3" in res.stdout
