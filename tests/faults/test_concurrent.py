"""Two ``gen-reference`` processes with the same config at once: one complete, valid dataset."""

from __future__ import annotations

import json

import pandas as pd
from faultlib import popen

from gcpo_cli.env.factory import env_config
from gcpo_cli.hydra_configs import compose
from gcpo_cli.reference.dataset import load_dataset


def test_two_concurrent_writers_of_one_dataset_leave_one_complete_file(tmp_path):
    args = ("gen-reference", "debug=smoke", "actuator=sea", "gen_reference.name=shared")
    procs = [popen(*args, f"hydra.run.dir=run{k}", cwd=tmp_path) for k in range(2)]
    for proc in procs:
        _, err = proc.communicate(timeout=240)
        assert proc.returncode == 0, err[-2000:]
    folder = tmp_path / "data" / "reference"
    assert sorted(p.name for p in folder.iterdir()) == ["shared.json", "shared.parquet"]
    digest = env_config(compose("gen_reference", ["debug=smoke", "actuator=sea"])).robot.digest()
    obs, actions, meta = load_dataset(folder / "shared.parquet", digest)  # checks every column
    assert (
        len(obs) == len(actions) == meta["rows"] == len(pd.read_parquet(folder / "shared.parquet"))
    )
    summaries = [json.loads((tmp_path / f"run{k}" / "summary.json").read_text()) for k in range(2)]
    assert summaries[0]["rows"] == summaries[1]["rows"] == meta["rows"]  # same config, same data


def test_a_sweep_whose_jobs_would_share_a_data_file_is_refused_before_it_runs(tmp_path):
    from faultlib import assert_one_line_error, gcpo, outputs_left

    res = gcpo("gen-reference", "-m", "debug=smoke", "actuator=sea", "seed=0,1", cwd=tmp_path)
    assert_one_line_error(res, "gen_reference.name=auto")
    assert not outputs_left(tmp_path)
