"""One definition of a κ violation: hand counts, and the same rates from every stage.

The cross-stage test runs the trot controller on one command with one seed three ways:
``gcpo gen-reference``, ``gcpo evaluate controller=trot`` and a direct loop over the
environment's ``info``. With η terminations off in both stages and the same first counted step
(η's grace period), the three see the same trajectory, so their rates must agree to within
float rounding (tolerance 1e-6); before this module existed, evaluate counted against the η
limits (25 rad/s, 5,000 rad/s²) and reported 0 % where the others reported 20-40 %.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from test_cli import gcpo, run_dirs

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.settings import KAPPA_NAMES
from gcpo_cli.env.violations import eta_exceeded, kappa_rates, kappa_violated
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose

SECONDS, ENVS, GRACE = 2.0, 2, 50
COMMAND = "[0.5,0.0,0.0]"
COMMON = ("actuator=pd", "seed=0", "constraints.eta.enabled=false")


def test_rates_count_steps_with_a_positive_cost_among_the_counted_ones():
    costs = np.zeros((4, 2, len(KAPPA_NAMES)))
    costs[0, 0, 1] = 1e-9  # any excess counts
    costs[1, 0, 1] = 5.0
    costs[1, 1, 3] = 2.0
    costs[3, 1, 1] = 7.0  # not counted below
    counted = np.ones((4, 2), bool)
    counted[3, 1] = False
    rates = kappa_rates(costs, counted)
    assert rates["joint_acceleration"] == pytest.approx(2 / 7)
    assert rates["zmp"] == pytest.approx(1 / 7)
    assert rates["joint_speed"] == 0.0
    assert kappa_violated(costs).shape == costs.shape
    assert all(np.isnan(v) for v in kappa_rates(costs, np.zeros((4, 2), bool)).values())


def test_eta_flags_use_the_eta_limits_not_the_kappa_ones():
    c = env_config(compose("env_info")).constraints
    qd = np.zeros((3, 12))
    qdd = np.zeros((3, 12))
    qd[0, 4] = c.kappa.joint_speed + 1  # a κ violation, far from η
    qd[1, 4] = -(c.eta.joint_speed + 1)
    qdd[2, 0] = c.eta.joint_acceleration + 1
    flags = eta_exceeded(qd, qdd, c)
    assert flags["joint_speed"].tolist() == [False, True, False]
    assert flags["joint_acceleration"].tolist() == [False, False, True]


def _direct_rates() -> dict[str, float]:
    """The trot in the environment, counted straight from info["costs"]."""
    plain = resolved(compose("gen_reference", list(COMMON)))
    cfg = env_config(plain)
    steps = int(round(SECONDS / cfg.control_dt))
    plain["task"]["max_episode_steps"] = steps + 1
    env = make_vector_env(ENVS, plain)
    trot = TrotController(
        cfg.robot,
        ENVS,
        cfg.control_dt,
        cfg.kp,
        TrotParams.from_config(plain["controller"]),
    )
    obs, _ = env.reset(seed=0, options={"command": np.tile([0.5, 0.0, 0.0], (ENVS, 1))})
    costs = []
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(trot.act(obs))
        assert not (terminated | truncated).any()
        costs.append(info["costs"])
    env.close()
    costs = np.stack(costs)
    counted = np.zeros(costs.shape[:2], bool)
    counted[GRACE:] = True
    return kappa_rates(costs, counted)


def test_gen_reference_evaluate_and_a_direct_count_agree(tmp_path):
    res = gcpo(
        "gen-reference",
        *COMMON,
        f"gen_reference.num_envs={ENVS}",
        f"gen_reference.schedule=[{{command:{COMMAND},duration_s:{SECONDS}}}]",
        "gen_reference.name=cross",
        "gen_reference.action_noise.std=0",  # the trot's own actions, as the others run it
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    (gen_dir,) = run_dirs(tmp_path, "gen-reference")
    gen = json.loads((gen_dir / "summary.json").read_text())["segments"][0]
    res = gcpo(
        "evaluate",
        "controller=trot",
        "scenario=tracking",
        *COMMON,
        f"scenarios.tracking.schedule=[{{command:{COMMAND},duration_s:{SECONDS}}}]",
        f"evaluate.episodes={ENVS}",
        "evaluate.workers=1",
        f"evaluate.spawn_s={GRACE * 0.0025}",
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    (ev_dir,) = run_dirs(tmp_path, "evaluate")
    summary = pd.read_csv(ev_dir / "trot" / "tracking" / "summary.csv").iloc[0]
    assert "|q̈| > 300 rad/s²" in res.stdout  # the limit the table was counted against
    direct = _direct_rates()
    assert direct["joint_acceleration"] > 0.05  # the trot's touchdowns break 300 rad/s²
    for name in KAPPA_NAMES:
        assert gen["kappa_violation_rate"][name] == pytest.approx(direct[name], abs=1e-6), name
        assert summary[f"violation_pct_{name}"] / 100 == pytest.approx(direct[name], abs=1e-6), name
    trace = pd.read_parquet(ev_dir / "trot" / "tracking" / "traces.parquet")
    over = (trace.filter(like="qdd_").abs() > 300).any(axis=1)
    share = over[trace["step"] >= GRACE].mean()
    assert share == pytest.approx(direct["joint_acceleration"], abs=1e-6)
