"""gcpo plot: every kind from small run directories made here, checked against hand counts."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from test_cli import gcpo

from gcpo_cli.plot.kinds import KINDS, render
from gcpo_cli.robot import JOINT_NAMES


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def _config(run: Path, cfg: dict) -> None:
    run.mkdir(parents=True, exist_ok=True)
    (run / "resolved_config.yaml").write_text(yaml.safe_dump(cfg))


def evaluate_run(root: Path, steps: int = 600) -> Path:
    """An evaluate run directory with a trot agent: constraints and tracking traces."""
    run = root / "evaluate"
    _config(
        run,
        {
            "stage": "evaluate",
            "sim": {"backend": "pybullet"},
            "checkpoint": None,
            "constraints": {
                "kappa": {"joint_speed": {"limit": 15.0}, "joint_acceleration": {"limit": 300.0}}
            },
        },
    )
    rng = np.random.default_rng(0)
    t = np.arange(steps) * 0.0025
    frame = {
        "env": np.repeat([0, 1], steps // 2),
        "episode": np.repeat([0, 1], steps // 2),
        "time_s": np.tile(t[: steps // 2], 2),
        "segment": np.tile((t[: steps // 2] > 0.5), 2),
        "command_forward": np.tile(np.where(t[: steps // 2] > 0.5, 0.5, 0.0), 2),
        "command_lateral": 0.0,
        "command_yaw_rate": 0.0,
        "base_forward_velocity": rng.uniform(0, 0.8, steps),
        "base_lateral_velocity": rng.normal(0, 0.05, steps),
        "base_yaw_rate": rng.normal(0, 0.05, steps),
        "fell": False,
    }
    for k, j in enumerate(JOINT_NAMES):
        frame[f"qd_{j}"] = rng.normal(0, 2 + k, steps)
        frame[f"qdd_{j}"] = rng.normal(0, 100 + 20 * k, steps)
    traces = pd.DataFrame(frame)
    traces.loc[5, "fell"] = True
    traces.loc[5, "qd_LF_HAA"] = 99.0  # a fallen step: left out of every figure
    for scenario in ("constraints", "tracking"):
        (run / "trot" / scenario).mkdir(parents=True)
        traces.to_parquet(run / "trot" / scenario / "traces.parquet")
    pd.DataFrame(
        {
            "forward_velocity_lo": [0.0, 0.4],
            "forward_velocity_hi": [0.4, 0.8],
            "steps": [10, 10],
            "summed_torque_mean_nm": [60.0, 80.0],
            "summed_torque_std_nm": [5.0, 7.0],
        }
    ).to_csv(run / "trot" / "constraints" / "torque_by_velocity.csv", index=False)
    return run


def train_runs(root: Path) -> list[Path]:
    """Two seeds of one config (a sweep), another algorithm, and the first with another lr."""
    runs = []
    for name, algo, seed, scale, lr in (
        ("0", "gcpo", 0, 1.0, 3e-4),
        ("1", "gcpo", 1, 2.0, 3e-4),
        ("2", "ppo", 0, 0.5, 3e-4),
        ("3", "gcpo", 0, 3.0, 1e-3),
    ):
        run = root / "train" / name
        _config(
            run,
            {
                "stage": "train",
                "algo": {"name": algo, "lr": lr},
                "sim": {"backend": "pybullet"},
                "seed": seed,
            },
        )
        steps = np.arange(1, 6) * 1000
        pd.DataFrame(
            {
                "kind": "ppo",
                "env_steps": steps,
                "discounted_return": scale * steps / 1e3,
                "reward_mean": 0.1,
            }
        ).to_csv(run / "metrics.csv", index=False)
        runs.append(run)
    return runs


def compare_run(root: Path) -> Path:
    run = root / "compare"
    _config(run, {"stage": "compare-sims", "compare": {"sims_table_actuator": "pd"}})
    rows = [
        {
            "sim": s,
            "actuator": a,
            "iteration": i,
            "env_steps": 128 * i,
            "discounted_return": -1.0 + 0.1 * i,
        }
        for s in ("pybullet", "mujoco")
        for a in ("pd", "sea")
        for i in (1, 2)
    ]
    pd.DataFrame(rows).to_csv(run / "curves.csv", index=False)
    summary = {
        "paper_training_time_s": {"RaiSim": 1031.6, "PyBullet": 2044.0, "MuJoCo": 1820.8},
        "runs": [
            {"sim": s, "actuator": "pd", "time_paper_steps_s": t, "time_basis": "extrapolated"}
            for s, t in (("pybullet", 4000.0), ("mujoco", 3000.0))
        ],
    }
    (run / "summary.json").write_text(json.dumps(summary))
    return run


def fit_run(root: Path) -> Path:
    run = root / "fit"
    _config(run, {"stage": "fit-actuator"})
    rng = np.random.default_rng(1)
    n = 400
    measured = rng.normal(0, 10, n)
    pd.DataFrame(
        {
            "joint": np.repeat(["LF_KFE", "RF_KFE"], n // 2),
            "block": np.tile(np.repeat([0, 1], n // 4), 2),
            "step": np.arange(n),
            "measured_nm": measured,
            "network_nm": measured + rng.normal(0, 1, n),
            "ideal_pd_nm": measured + rng.normal(0, 4, n),
        }
    ).to_parquet(run / "validation.parquet")
    (run / "summary.json").write_text(json.dumps({"control_dt": 0.0025}))
    return run


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    return {
        "evaluate": [evaluate_run(root)],
        "train": train_runs(root),
        "compare-sims": [compare_run(root)],
        "fit-actuator": [fit_run(root)],
    }


@pytest.fixture(scope="module")
def rendered(runs, tmp_path_factory) -> dict[str, list[Path]]:
    """Every kind drawn once, PNG and PDF, into one folder."""
    out = tmp_path_factory.mktemp("figures")
    return {k: render(k, runs[KINDS[k][0]], out, "both", "discounted_return", None) for k in KINDS}


@pytest.mark.parametrize("kind", list(KINDS))
def test_every_kind_renders_png_pdf_and_its_numbers(rendered, kind):
    paths = rendered[kind]
    pngs = [p for p in paths if p.suffix == ".png"]
    assert pngs and all(p.with_suffix(".pdf").read_bytes()[:5] == b"%PDF-" for p in pngs)
    for png in pngs:
        width, height = png_size(png)
        assert 500 <= width <= 2500 and 300 <= height <= 2000, (png.name, width, height)
        meta = json.loads(png.with_suffix(".json").read_text())
        assert meta["kind"] == kind


def test_kde_bandwidth_is_scotts_rule(rendered):
    (sidecar,) = [p for p in rendered["kde"] if p.name == "kde_velocity.json"]
    meta = json.loads(sidecar.read_text())
    (entry,) = meta["runs"]
    n = entry["kde_samples"]
    assert n == 599 == entry["steps"]  # the fallen step is left out
    for joint in entry["joints"].values():
        inside = joint["n"]  # the KDE is fitted on the samples inside the axis range
        assert n * 0.95 <= inside <= n and joint["scott_factor"] == pytest.approx(
            inside ** (-1 / 6)
        )


def test_kde_axis_spans_the_bulk_and_counts_what_lies_outside(runs, rendered):
    """The y-range is +-max(2 x limit, 99th percentile of |value|), not the outliers'."""
    (sidecar,) = [p for p in rendered["kde"] if p.name == "kde_acceleration.json"]
    meta = json.loads(sidecar.read_text())
    traces = pd.read_parquet(runs["evaluate"][0] / "trot" / "constraints" / "traces.parquet")
    kept = traces[~traces["fell"]]
    values = np.abs(kept.filter(like="qdd_").to_numpy())
    span = max(2 * 300.0, np.percentile(values, 99))
    assert meta["y_range"] == pytest.approx([-span, span])
    (entry,) = meta["runs"]
    hand = 100.0 * (np.abs(kept["qdd_RH_KFE"]) > span).mean()
    assert entry["joints"]["RH_KFE"]["outside_range_pct"] == pytest.approx(hand)
    assert hand > 0  # the fixture's widest joint has samples beyond the bulk


def test_scatter_share_is_a_hand_count(runs, rendered):
    (sidecar,) = [p for p in rendered["scatter"] if p.name == "scatter_velocity.json"]
    meta = json.loads(sidecar.read_text())
    traces = pd.read_parquet(runs["evaluate"][0] / "trot" / "constraints" / "traces.parquet")
    kept = traces[~traces["fell"]]
    for joint in ("LF_HAA", "RH_KFE"):
        hand = 100.0 * sum(abs(v) > 15.0 for v in kept[f"qd_{joint}"]) / len(kept)
        assert meta["runs"][0]["violating_pct"][joint] == pytest.approx(hand)
    assert meta["runs"][0]["violating_pct"]["RH_KFE"] > 0  # the test data do cross the limit


def test_curves_average_a_seed_sweep(rendered):
    (sidecar,) = [p for p in rendered["curves"] if p.suffix == ".json"]
    series = json.loads(sidecar.read_text())["series"]
    sweep = next(s for s in series if s["label"] == "gcpo (pybullet), 2 seeds")
    np.testing.assert_allclose(sweep["mean"], [1.5, 3.0, 4.5, 6.0, 7.5])
    np.testing.assert_allclose(sweep["std"], [0.5, 1.0, 1.5, 2.0, 2.5])
    labels = [s["label"] for s in series]
    assert labels[1:] == ["ppo (pybullet, seed 0)", "gcpo (pybullet, seed 0)"]  # lr differs


@pytest.mark.parametrize(
    ("kind", "source", "named"),
    [
        ("kde", "train", "'gcpo evaluate'"),
        ("actuator", "train", "fit-actuator"),
        ("sims", "evaluate", "compare-sims"),
        ("curves", "evaluate", "'gcpo train'"),
    ],
)
def test_missing_data_names_the_stage(runs, tmp_path, kind, source, named):
    res = gcpo("plot", kind, str(runs[source][0]), "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert res.returncode == 2 and named in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


def test_missing_file_names_stage_and_file(tmp_path):
    run = fit_run(tmp_path)
    (run / "validation.parquet").unlink()
    res = gcpo("plot", "actuator", str(run), cwd=tmp_path)
    assert res.returncode == 2
    assert "validation.parquet" in res.stderr and "gcpo fit-actuator" in res.stderr
