"""``gcpo evaluate``: the delay line, the figures against hand counts, every scenario in a real
smoke run on a tiny checkpoint, the trot baseline, and the bad-input errors."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import actuator_config
from test_cli import REPO, gcpo, run_dirs

from gcpo_cli.env.delay import DelayLine
from gcpo_cli.errors import GcpoError
from gcpo_cli.evaluate import metrics, summaries
from gcpo_cli.evaluate.scenario import Perturbation, check, variants
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose
from gcpo_cli.plot.sources import evaluate_agents
from gcpo_cli.robot import RobotDescription

SCENARIOS = (
    "tracking",
    "delay",
    "weak_actuator",
    "gravity",
    "push",
    "payload",
    "control_rate",
    "constraints",
)
FAST = ("debug=smoke", "actuator=sea")  # the analytic drive: no fitted network needed


def test_delay_line_applies_the_action_sent_exactly_k_steps_before():
    dt = 0.0025
    line = DelayLine(np.array([0.0, 17.5, 7.5]), dt, np.random.default_rng(1))
    line.reset(np.arange(3), np.full((3, 12), -1.0))
    seen = []
    for t in range(400):
        applied, k = line(np.full((3, 12), float(t)))
        expected = np.where(t - k >= 0, t - k, -1.0)  # before step 0: the start pose
        np.testing.assert_array_equal(applied[:, 0], expected)
        np.testing.assert_array_equal(applied, applied[:, :1].repeat(12, axis=1))
        seen.append(k)
    seen = np.array(seen)
    assert (seen[:, 0] == 0).all()
    assert set(seen[:, 1]) == set(range(8))  # round(U[0, 17.5] / 2.5): 0..7 steps
    assert seen[:, 2].max() == 3


def test_torque_bins_by_measured_forward_velocity():
    bins = metrics.torque_by_velocity(
        np.array([0.01, 0.05, 0.12, 0.31, -0.02]), np.array([10.0, 20.0, 30.0, 40.0, 5.0]), 0.1
    )
    assert bins["forward_velocity_lo"].round(6).tolist() == [-0.1, 0.0, 0.1, 0.3]
    assert bins["steps"].tolist() == [1, 2, 1, 1]
    assert bins["summed_torque_mean_nm"].tolist() == [5.0, 15.0, 30.0, 40.0]


def test_largest_survived_delay_stops_at_the_first_fall():
    frame = pd.DataFrame({"delay_ms": [0.0, 10.0, 20.0, 30.0], "falls": [0, 0, 1, 0]})
    assert summaries.max_survived(frame, "delay_ms") == 10.0
    assert summaries.max_survived(frame.assign(falls=[1, 0, 0, 0]), "delay_ms") is None


def test_grid_expands_and_command_line_knobs_replace_their_axis():
    grid = {"push_n": [50.0, 100.0], "push_s": [1.0, 2.0]}
    assert len(variants(grid, {}, "s")) == 4
    only = variants(grid, {"push_n": 75.0, "delay_ms": None}, "s")
    assert [(v.push_n, v.push_s) for v in only] == [(75.0, 1.0), (75.0, 2.0)]
    assert variants({}, {"delay_ms": 17.5}, "s") == [Perturbation(delay_ms=17.5)]


@pytest.mark.parametrize(
    ("perturbation", "message"),
    [
        (Perturbation(delay_ms=-1.0), "a delay in [0, 200] ms"),
        (Perturbation(gravity=0.0), "gravity in (0, 30] m/s^2"),
        (Perturbation(control_hz=300.0), "400/k Hz for an integer k"),
        (Perturbation(weak_joint="LF_XYZ"), "one of ['LF_HAA'"),
        (Perturbation(payload=-0.1), "a base-mass fraction in [0, 2]"),
        (Perturbation(push_n=100.0), "a duration > 0 s with push_n = 100.0 N"),
    ],
)
def test_out_of_range_scenario_values_name_the_valid_range(perturbation, message):
    with pytest.raises(GcpoError, match=re.escape(message)):
        check(perturbation, 0.0025, 48.0, "perturb")


def _tiny_checkpoint(path, **robot_changes):
    """A real checkpoint file (save_checkpoint) of an untrained policy with small layers."""
    from gcpo_cli.rl.checkpoint import build_policy, save_checkpoint

    cfg = resolved(compose("train", ["actuator=sea"]))
    cfg["robot"].update(robot_changes)
    arch = {"actor_hidden": [16], "critic_hidden": [16], "init_std": 0.1}
    nominal = RobotDescription.from_config(cfg["robot"]).nominal_q
    policy = build_policy(arch, nominal)
    save_checkpoint(path, {"policy": policy.state_dict()}, arch, cfg, {})
    return path


@pytest.fixture(scope="module")
def smoke_all(tmp_path_factory):
    """``scenario=all`` in debug=smoke for a tiny checkpoint: the policy and the trot, every
    scenario, one run directory."""
    cwd = tmp_path_factory.mktemp("evaluate")
    ckpt = _tiny_checkpoint(cwd / "tiny.pt")
    res = gcpo("evaluate", f"checkpoint={ckpt}", "scenario=all", *FAST, cwd=cwd)
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(cwd, "evaluate")
    return out, res.stdout


def test_every_scenario_writes_its_files_with_the_documented_columns(smoke_all):
    out, _ = smoke_all
    for agent in ("policy", "trot"):
        for name in SCENARIOS:
            where = out / agent / name
            trace = pd.read_parquet(where / "traces.parquet")
            assert list(trace.columns) == ["agent", "scenario", *metrics.trace_columns()]
            assert len(trace) > 0 and (trace["agent"] == agent).all()
            episodes = pd.read_csv(where / "episodes.csv")
            summary = pd.read_csv(where / "summary.csv")
            for frame in (episodes, summary):
                assert {"rms_forward", "violation_pct_joint_speed", "min_stance_legs"} <= set(
                    frame.columns
                )
            assert json.loads((where / "summary.json").read_text())["headline"]
    push = pd.read_csv(out / "policy" / "push" / "push_survival.csv")
    assert push["push_n"].tolist() == [50.0, 75.0, 100.0, 120.0] and push.shape[1] == 4
    bins = pd.read_csv(out / "trot" / "constraints" / "torque_by_velocity.csv")
    assert bins["steps"].sum() > 0
    delays = pd.read_parquet(out / "trot" / "delay" / "traces.parquet")
    most = delays.groupby("variant")["delay_steps"].max()
    assert most.iloc[0] == 0 and most.iloc[-1] == 12  # d = 0 ... 30 ms at 2.5 ms steps


def test_combined_table_sets_policy_trot_and_paper_side_by_side(smoke_all):
    out, stdout = smoke_all
    table = pd.read_csv(out / "combined.csv")
    assert list(table.columns) == ["scenario", "title", "metric", "policy", "trot", "paper"]
    assert set(table["scenario"]) == set(SCENARIOS)
    delay = table[(table["scenario"] == "delay") & (table["metric"] == "rms_forward")].iloc[0]
    assert delay["paper"].startswith("0.1736")
    assert (out / "combined.md").read_text().startswith("| scenario |")
    assert "resolved_config.yaml" in {p.name for p in out.iterdir()}
    assert "gcpo evaluate" in stdout


def test_scenario_tables_print_their_headers_on_one_line_in_80_columns(smoke_all):
    """Captured output is 80 columns wide (not a terminal): every per-scenario table keeps its
    header unfolded, the tracking figures and the κ rates in two tables."""
    _, stdout = smoke_all
    lines = stdout.splitlines()
    tracking = ("command", "falls", "fwd", "lat", "yaw", "feet %", "Σ|τ|")
    kappa = ("q̇", "q̈", "foot", "ZMP", "contacts", "legs≥")
    assert any(all(w in line for w in tracking) for line in lines), stdout[:2000]
    assert any(all(w in line for w in kappa) for line in lines), stdout[:2000]


def test_control_rate_queries_the_agent_every_kth_step_and_holds_its_action():
    from gcpo_cli.env.commands import Segment
    from gcpo_cli.evaluate.runner import run_batch
    from gcpo_cli.evaluate.scenario import Scenario

    class Counting:
        calls = 0

        def reset(self, env_ids):
            pass

        def act(self, obs):
            Counting.calls += 1
            return obs[:, 10:22] + 0.01 * Counting.calls  # a new target at every query

    cfg = resolved(compose("evaluate", ["actuator=pd"]))
    scenario = Scenario(
        "probe",
        "probe",
        [Segment(np.zeros(3), 9, False)],
        1,
        [Perturbation()],
        {},
        {},
        0,
        None,
        1.0,
        (),
        "forward",
        (),
    )
    batch = run_batch(
        scenario,
        scenario.variants,
        np.array([0]),
        np.array([0]),
        cfg,
        lambda n, env: Counting(),
        2,
        0.0025,
        1,
        0,
    )
    assert Counting.calls == 5  # steps 0, 2, 4, 6, 8
    assert batch.steps["q"].shape == (9, 1, 12)


def test_weak_drive_halves_one_joints_gain():
    from gcpo_cli.actuator.factory import make_actuator

    scale = np.ones(12)
    scale[2] = 0.5
    for kind in (actuator_config("pd", kd=0.0), actuator_config("sea", kd=0.0)):
        weak = make_actuator({**kind, "position_gain_scale": scale.tolist()}, 1)
        full = make_actuator(kind, 1)
        q = np.zeros((1, 12))
        weak.reset(np.arange(1), q)
        full.reset(np.arange(1), q)
        target = np.full((1, 12), 0.1)
        for _ in range(5):  # the sea drive's delay and lag
            tw = weak(target, q, q, np.array([0.0025]))
            tf = full(target, q, q, np.array([0.0025]))
        np.testing.assert_allclose(tw[0, 2], 0.5 * tf[0, 2], rtol=1e-6)
        np.testing.assert_allclose(tw[0, [0, 1, 3]], tf[0, [0, 1, 3]])


def test_pushes_reach_the_pushed_instance_through_worker_processes():
    from gcpo_cli.env.factory import make_vector_env

    cfg = resolved(compose("evaluate", ["actuator=pd"]))
    env = make_vector_env(2, cfg, workers=2)
    try:
        obs, _ = env.reset(seed=0, options={"command": np.zeros((2, 3))})
        env.push(np.array([1]), np.array([[0.0, 300.0, 0.0]]), np.array([0.1]))
        q0 = obs[:, 10:22]
        for _ in range(40):
            obs, *_, info = env.step(q0)
        lateral = info["base_twist"][:, 1]
        assert lateral[1] > 0.3 and abs(lateral[0]) < 0.05
    finally:
        env.close()


def test_checkpoints_for_another_layout_or_robot_are_refused(tmp_path):
    from gcpo_cli.stages.evaluate import validate

    def check_with(path) -> None:
        validate(compose("evaluate", [f"checkpoint={path}", *FAST]))

    with pytest.raises(GcpoError, match="no checkpoint at"):
        check_with(tmp_path / "missing.pt")
    torch.save({"weights": torch.zeros(3)}, tmp_path / "foreign.pt")
    with pytest.raises(GcpoError, match="not a gcpo training checkpoint"):
        check_with(tmp_path / "foreign.pt")
    other = _tiny_checkpoint(tmp_path / "other.pt", foot_radius=0.05)
    with pytest.raises(GcpoError, match="different robot"):
        check_with(other)
    wide = _tiny_checkpoint(tmp_path / "wide.pt")
    payload = torch.load(wide, weights_only=True)
    payload["info"]["obs_layout"] = ["x"] * 120
    torch.save(payload, wide)
    with pytest.raises(GcpoError, match="different observation layout"):
        check_with(wide)
    run = tmp_path / "run" / "checkpoints"
    run.mkdir(parents=True)
    _tiny_checkpoint(run / "last.pt")
    check_with(tmp_path / "run")  # a run directory means its checkpoints/last.pt


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--delay-ms", "-5"), "perturb.delay_ms"),
        (("--gravity", "0"), "gravity in (0, 30]"),
        (("scenario=nope",), "unknown option 'nope'"),
        ((), "config key 'checkpoint'"),
    ],
)
def test_bad_evaluate_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, message):
    res = gcpo("evaluate", *FAST, *args, cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and message in lines[0], res.stderr
    assert not (tmp_path / "outputs").exists()


def test_an_evaluation_repeats_exactly_under_its_seed(tmp_path):
    """Delays, initial poses and respawns are all drawn from the seed."""
    tables = []
    for k in range(2):
        cwd = tmp_path / str(k)
        cwd.mkdir()
        res = gcpo("evaluate", "controller=trot", "scenario=delay", "seed=4", *FAST, cwd=cwd)
        assert res.returncode == 0, res.stderr
        (out,) = run_dirs(cwd, "evaluate")
        tables.append(pd.read_parquet(out / "trot" / "delay" / "traces.parquet"))
    pd.testing.assert_frame_equal(tables[0], tables[1])
    assert tables[0]["delay_steps"].max() > 0


def test_the_shipped_policy_evaluates_right_after_install(tmp_path):
    """pretrained/gcpo_policy.pt from any directory, with no stage run before: evaluate finds
    the checkpoint and, with no network at actuator.path, the one it was trained on."""
    res = gcpo(
        "evaluate",
        "checkpoint=pretrained/gcpo_policy.pt",
        "scenario=tracking",
        "debug=smoke",
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    assert "pretrained/anydrive.pt" in res.stderr  # said which network it took
    (out,) = run_dirs(tmp_path, "evaluate")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["checkpoint"].endswith("pretrained/gcpo_policy.pt")
    provenance = json.loads((REPO / "pretrained" / "gcpo_policy.json").read_text())
    assert {"command", "commit", "budget", "evaluation"} <= set(provenance)
    (agent,) = evaluate_agents(out)  # no train run beside it: the legend reads the checkpoint
    assert agent.label == f"gcpo (pybullet, seed {provenance['seed']})" and agent.key == "gcpo"
