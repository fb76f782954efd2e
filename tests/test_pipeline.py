"""The pipeline as a user runs it: fit-actuator -> gen-reference -> train -> export, resume."""

from __future__ import annotations

import importlib.util
import json
import math
import signal
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from test_cli import REPO, gcpo, run_dirs

from gcpo_cli.rl.checkpoint import load_checkpoint
from gcpo_cli.rl.tensorboard import tag
from tests.conftest import default_sigint


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A directory with a smoke actuator network and a smoke reference dataset (defaults' names)."""
    cwd = tmp_path_factory.mktemp("pipeline")
    for stage in ("fit-actuator", "gen-reference"):
        res = gcpo(stage, "debug=smoke", cwd=cwd)
        assert res.returncode == 0, res.stderr
    return cwd


def test_fit_actuator_leaves_a_network_the_environment_runs_on(workdir):
    (out,) = run_dirs(workdir, "fit-actuator")
    summary = json.loads((out / "summary.json").read_text())
    rmse = summary["rmse_nm"]
    assert rmse["network"]["val"] < rmse["ideal_pd"]["val"]
    assert summary["samples"]["val"] > 0 and summary["samples"]["train"] > 0
    held_out = pd.read_parquet(out / "validation.parquet")
    assert len(held_out) == summary["samples"]["val"]
    res = gcpo("plot", "actuator", str(out), cwd=workdir)  # the figure from the real run
    assert res.returncode == 0, res.stderr
    meta = json.loads((out / "plots" / "actuator.json").read_text())
    assert meta["rmse_nm"]["network"] == pytest.approx(rmse["network"]["val"], rel=1e-4)
    assert (out / "torque_fit.png").read_bytes()[:4] == b"\x89PNG"
    data = workdir / "data" / "actuator"
    log = pd.read_parquet(data / "anydrive.parquet")
    assert list(log.columns[:3]) == ["segment", "time_s", "joint"] and len(log) % 12 == 0
    assert (data / "anydrive.torchscript.pt").exists() and (data / "anydrive.json").exists()
    # the collected data is itself a valid log: refit from it
    args = (
        "debug=smoke",
        "fit_actuator.name=again",
        "fit_actuator.logs=data/actuator/anydrive.parquet",
    )
    res = gcpo("fit-actuator", *args, cwd=workdir)
    assert res.returncode == 0, res.stderr
    res = gcpo("rollout", "debug=smoke", "actuator=net", cwd=workdir)
    assert res.returncode == 0, res.stderr


def metrics(run) -> pd.DataFrame:
    timings = ["wall_s", "steps_per_s", "collect_s", "update_s", "eval_s"]
    frame = pd.read_csv(run / "metrics.csv")
    return frame.drop(columns=[c for c in timings if c in frame])


def assert_tensorboard_matches_metrics(run) -> set[str]:
    """Every number of metrics.csv, read back from the run's TensorBoard event files at its
    plan step (float32 there), and nothing more; returns the tags."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    board = EventAccumulator(str(run / "tensorboard"), size_guidance={"scalars": 0})
    board.Reload()
    frame = pd.read_csv(run / "metrics.csv")
    numeric = [c for c in frame.columns if pd.api.types.is_numeric_dtype(frame[c])]
    assert set(board.Tags()["scalars"]) == {tag(c) for c in numeric if frame[c].notna().any()}
    for column in numeric:
        written = (
            {e.step: e.value for e in board.Scalars(tag(column))}
            if frame[column].notna().any()
            else {}
        )
        expected = {
            int(i): float(v)
            for i, v in zip(frame["plan_index"], frame[column], strict=True)
            if not math.isnan(v)
        }
        assert written.keys() == expected.keys(), column
        for step, value in expected.items():
            assert written[step] == pytest.approx(value, rel=1e-6, abs=1e-6), (column, step)
    return set(board.Tags()["scalars"])


def test_train_smoke_runs_all_phases_and_exports(workdir):
    res = gcpo(
        "train",
        "debug=smoke",
        "train.export=true",
        "train.eval.keep=2",
        "train.logger=tensorboard",
        "train.eval.background=true",  # the default path (debug=smoke evaluates in process)
        "seed=5",
        cwd=workdir,
    )
    assert res.returncode == 0, res.stderr
    run = [
        r
        for r in run_dirs(workdir, "train")
        if "seed: 5" in (r / "resolved_config.yaml").read_text()
    ][0]
    m = pd.read_csv(run / "metrics.csv")
    assert list(dict.fromkeys(m["kind"])) == ["guided", "acppo", "hcppo"]
    assert m["env_steps"].iloc[-1] == json.loads((run / "summary.json").read_text())["env_steps"]
    assert {"violation_rate_joint_speed", "eta_fall", "tracking_rms_forward", "approx_kl"} <= set(
        m.columns
    )
    assert (run / "checkpoints" / "last.pt").exists() and (run / "checkpoints" / "best.pt").exists()
    assert (run / "policy.onnx").exists() and (run / "policy.torchscript.pt").exists()
    # best.pt is the step of the best periodic evaluation (its training reward is no score)
    evals = m[m["eval_rms_forward_max"].notna()]
    score = -evals["eval_rms_forward_max"] - 1e3 * evals["eval_falls"]
    best = evals.loc[score.idxmax()]  # the first of equal scores, as the runner keeps it
    saved = load_checkpoint(run / "checkpoints" / "best.pt")["info"]
    assert saved["plan_index"] == int(best["plan_index"]) + 1, (saved, best)
    # train.eval.keep=2: the two best evaluated policies are kept, the others deleted
    ranked = evals.assign(score=score).sort_values(["score", "env_steps"], ascending=[False, True])
    kept = sorted(p.name for p in (run / "checkpoints").glob("eval_*.pt"))
    assert len(evals) > 2 and kept == sorted(f"eval_{s}.pt" for s in ranked["env_steps"][:2])
    first = load_checkpoint(run / "checkpoints" / f"eval_{ranked['env_steps'].iloc[0]}.pt")
    assert first["info"]["plan_index"] == saved["plan_index"]
    res = gcpo(
        "export",
        str(run / "checkpoints" / "best.pt"),
        "--out",
        str(workdir / "exported"),
        cwd=workdir,
    )
    assert res.returncode == 0, res.stderr
    assert (workdir / "exported" / "policy.onnx").exists()
    res = gcpo("plot", "curves", str(run), "--format", "pdf", cwd=workdir)
    assert res.returncode == 0, res.stderr
    assert (run / "plots" / "curves_discounted_return.pdf").read_bytes()[:5] == b"%PDF-"
    tags = assert_tensorboard_matches_metrics(run)
    assert {"eval/eval_falls", "losses/approx_kl", "timing/eval_s", "guided/guided_mse_val"} <= tags


def _learning_bench(workdir, tmp_path):
    """A learning benchmark's --out around the smoke run: its metrics and a results.json."""
    run = [
        r
        for r in run_dirs(workdir, "train")
        if "seed: 5" in (r / "resolved_config.yaml").read_text()
    ][0]
    bench = tmp_path / "bench"
    (bench / "runs" / "gcpo").mkdir(parents=True)
    (bench / "runs" / "gcpo" / "metrics.csv").write_text((run / "metrics.csv").read_text())
    chosen = run / "checkpoints" / "best.pt"
    gcpo_result = {"checkpoint": str(chosen), "env_steps": 999, "teacher_steps": 100}
    gcpo_result |= {"selection": {"best.pt": [0, 0.1]}, "tracking": {"segments": []}}
    results = {"budget": 5000, "overrides": ["reward.terms.linear_velocity.coef=8.0"]}
    results |= {"teacher": "trot_omni", "experiment": "walk_omni", "seed": 1}
    results |= {"commit": "abc1234", "machine": "test", "results": {"gcpo": gcpo_result}}
    (bench / "results.json").write_text(json.dumps(results))
    return bench, chosen


def test_ship_copies_the_chosen_policy_with_the_command_that_made_it(workdir, tmp_path):
    """benchmarks/slow/ship.py: the chosen checkpoint without optimiser state, pointed at the
    shipped network, its provenance command complete (experiment, seed, overrides) and the
    benchmark's own commit; a network already in the output keeps its provenance file."""
    bench, chosen = _learning_bench(workdir, tmp_path)
    out = tmp_path / "pretrained"
    out.mkdir()
    net = out / "anydrive.pt"
    net.write_bytes((workdir / "data" / "actuator" / "anydrive.pt").read_bytes())
    provenance = '{"file": "pretrained/anydrive.pt", "commit": "61f483e"}\n'
    (out / "anydrive.json").write_text(provenance)
    ship = [sys.executable, str(REPO / "benchmarks" / "slow" / "ship.py"), "--bench", str(bench)]
    res = subprocess.run([*ship, "--net", str(net), "--out", str(out)], capture_output=True)
    assert res.returncode == 0, res.stderr
    assert (out / "anydrive.json").read_text() == provenance
    info = json.loads((out / "gcpo_policy.json").read_text())
    assert "--experiment walk_omni --seed 1" in info["command"]
    assert info["command"].endswith("--override reward.terms.linear_velocity.coef=8.0")
    assert info["commit"] == "abc1234" and info["seed"] == 1
    original = load_checkpoint(chosen)
    assert info["picked_at_env_steps"] == original["info"]["env_steps"] + 100
    shipped = load_checkpoint(out / "gcpo_policy.pt")
    assert shipped["config"]["actuator"]["path"] == "pretrained/anydrive.pt"
    assert set(shipped["trainer"]) == {"policy", "counters"}
    for key, value in original["trainer"]["policy"].items():
        assert np.array_equal(np.asarray(shipped["trainer"]["policy"][key]), np.asarray(value))
    # a network from elsewhere is copied in, with provenance from its fit sidecar; a MuJoCo
    # benchmark's command carries its --sim
    results = json.loads((bench / "results.json").read_text())
    (bench / "results.json").write_text(json.dumps({**results, "sim": "mujoco"}))
    fresh = tmp_path / "fresh"
    res = subprocess.run(
        [*ship, "--net", str(workdir / "data" / "actuator" / "anydrive.pt"), "--out", str(fresh)],
        capture_output=True,
    )
    assert res.returncode == 0, res.stderr
    assert (fresh / "anydrive.pt").read_bytes() == net.read_bytes()
    assert {"seed", "validation_rmse_nm", "samples"} <= set(
        json.loads((fresh / "anydrive.json").read_text())
    )
    command = json.loads((fresh / "gcpo_policy.json").read_text())["command"]
    assert "--experiment walk_omni --sim mujoco --seed 1" in command
    # the teacher's overrides, and the robustness figures beside the tracking ones
    weak = {"LF_KFE kp24": {"falls": 0, "rms_forward": 0.1}}
    gcpo = {**results["results"]["gcpo"], "robustness": {"weak_actuator": weak}}
    with_teacher = {**results, "reference_overrides": ["gen_reference.delay_ms=17.5"]}
    (bench / "results.json").write_text(json.dumps({**with_teacher, "results": {"gcpo": gcpo}}))
    ship_again = [*ship, "--net", str(fresh / "anydrive.pt"), "--out", str(fresh)]
    res = subprocess.run(ship_again, capture_output=True)
    assert res.returncode == 0, res.stderr
    info = json.loads((fresh / "gcpo_policy.json").read_text())
    assert info["command"].endswith("--reference-override gen_reference.delay_ms=17.5")
    assert info["evaluation"]["gcpo evaluate scenario=weak_actuator"] == weak


def test_evaluate_runs_on_the_trained_policy_and_its_run_directory(workdir):
    """The policy of the smoke training above, through its run directory, on the network."""
    (run,) = [
        r
        for r in run_dirs(workdir, "train")
        if "seed: 5" in (r / "resolved_config.yaml").read_text()
    ]
    res = gcpo(
        "evaluate",
        f"checkpoint={run}",
        "debug=smoke",
        "scenario=gravity",
        "--delay-ms",
        "5",
        cwd=workdir,
    )
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(workdir, "evaluate")
    summary = json.loads((out / "policy" / "gravity" / "summary.json").read_text())
    assert summary["variants"] == ["d<=5ms g=1.62"]
    assert summary["headline"]["rms_forward"] >= 0
    assert json.loads((out / "summary.json").read_text())["checkpoint"].endswith("last.pt")
    res = gcpo("plot", "tracking", str(out), "--scenario", "gravity", cwd=workdir)
    assert res.returncode == 0, res.stderr
    (agent,) = json.loads((out / "plots" / "tracking.json").read_text())["agents"]
    assert agent["label"] == "gcpo (pybullet, seed 5)"


def test_render_writes_a_playable_video_of_the_trained_policy_beside_the_trot(workdir):
    """MP4 and GIF of the smoke run's policy and the trot, read back: frame count and size as
    configured, and every frame differs from the one before below the overlay (they move)."""
    import imageio.v3 as iio
    from PIL import Image

    (run,) = [
        r
        for r in run_dirs(workdir, "train")
        if "seed: 5" in (r / "resolved_config.yaml").read_text()
    ]
    args = ("debug=smoke", "render.agents=[policy,trot]", "render.commands=[[0.5,0,0,10]]")
    res = gcpo("render", f"checkpoint={run}", *args, cwd=workdir)
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(workdir, "render")
    summary = json.loads((out / "summary.json").read_text())
    frames = iio.imread(out / "video.mp4")
    steps = round(10 * 0.1 / 0.0025)  # the smoke duration_scale, 400 Hz
    assert summary["frames"] == steps // 16 == len(frames) == 25  # 25 fps: every 16th step
    assert frames.shape[1:] == (120, 2 * 160, 3)  # one row (pybullet), two 160 x 120 panels
    below_text = frames[:, 60:].astype(float)
    change = np.abs(np.diff(below_text, axis=0)).mean(axis=(1, 2, 3))
    assert (change > 0.5).all(), change
    assert [p["agent"] for p in summary["panels"]] == ["policy", "trot"]
    gif = Image.open(out / "video.gif")
    assert gif.size == (160, 60) and gif.n_frames == math.ceil(25 / 2)
    assert summary["rendered_frames_per_s"] > 0


def test_ctrl_c_saves_and_resume_finishes_the_plan_the_same_way_every_time(workdir):
    """Ctrl-C keeps the finished steps; a resume carries them over, starts fresh episodes at
    the cut (simulator states are not checkpointed; tests/test_rl.py checks that everything
    else continues exactly) and finishes the plan; two resumes of one cut agree exactly."""
    # a plan far longer than the smoke one, so that the run is still going when the signal
    # lands: with persistent environments a smoke iteration takes ~75 ms, and at 10 outer
    # iterations the run finished before a clean CI clone's signal did
    args = ("debug=smoke", "seed=7", "algo.schedule.outer_iterations=30", "train.eval.every=0")
    args += ("train.logger=tensorboard",)  # a resume's event files start with the cut's rows
    res = gcpo("train", *args, cwd=workdir)
    assert res.returncode == 0, res.stderr
    (full,) = [
        r
        for r in run_dirs(workdir, "train")
        if "seed: 7" in (r / "resolved_config.yaml").read_text()
    ]
    before = set(p.parent for p in (workdir / "outputs" / "train").glob("*/*/.hydra"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "gcpo_cli", "train", *args],
        cwd=workdir,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    for line in proc.stdout:
        if line.startswith("[5/"):  # a guided update and aCPPO iterations are done
            proc.send_signal(signal.SIGINT)
            break
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    (cut,) = set(p.parent for p in (workdir / "outputs" / "train").glob("*/*/.hydra")) - before
    assert "resume=" in err and (cut / "checkpoints" / "last.pt").exists()
    done = len(pd.read_csv(cut / "metrics.csv"))
    assert done < len(pd.read_csv(full / "metrics.csv"))
    resumed = []
    for _ in range(2):
        seen = set(p.parent for p in (workdir / "outputs" / "train").glob("*/*/.hydra"))
        res = gcpo("train", f"resume={cut}", cwd=workdir)
        assert res.returncode == 0, res.stderr
        (new,) = set(p.parent for p in (workdir / "outputs" / "train").glob("*/*/.hydra")) - seen
        resumed.append(metrics(new))
        assert_tensorboard_matches_metrics(new)
    reference = metrics(full)
    pd.testing.assert_frame_equal(resumed[0], resumed[1])
    pd.testing.assert_frame_equal(resumed[0].iloc[:done], reference.iloc[:done])
    assert resumed[0]["plan_index"].tolist() == reference["plan_index"].tolist()
    assert resumed[0]["env_steps"].iloc[-1] == reference["env_steps"].iloc[-1]


def test_a_checkpoint_from_before_train_logger_resumes(workdir, tmp_path):
    """A run saved before ``train.logger`` existed (its config without the key) resumes, with
    metrics.csv only."""
    import shutil

    from gcpo_cli.rl.checkpoint import save_checkpoint

    (run,) = [
        r
        for r in run_dirs(workdir, "train")
        if "seed: 5" in (r / "resolved_config.yaml").read_text()
    ]
    old = tmp_path / "old_run"
    shutil.copytree(run, old, ignore=shutil.ignore_patterns("tensorboard"))
    payload = load_checkpoint(old / "checkpoints" / "last.pt")
    del payload["config"]["train"]["logger"]
    save_checkpoint(
        old / "checkpoints" / "last.pt",
        payload["trainer"],
        payload["arch"],
        payload["config"],
        payload["info"],
    )
    seen = set(run_dirs(workdir, "train"))
    res = gcpo("train", f"resume={old}", cwd=workdir)
    assert res.returncode == 0, res.stderr
    (new,) = set(run_dirs(workdir, "train")) - seen  # the plan was done: nothing to add
    summary = json.loads((new / "summary.json").read_text())
    assert summary["env_steps"] == payload["info"]["env_steps"]
    pd.testing.assert_frame_equal(
        pd.read_csv(new / "metrics.csv"), pd.read_csv(run / "metrics.csv")
    )
    assert not (new / "tensorboard").exists()


def test_train_refuses_missing_inputs(tmp_path):
    res = gcpo("train", "debug=smoke", cwd=tmp_path)
    assert res.returncode == 2 and "gcpo fit-actuator" in res.stderr
    res = gcpo("train", "debug=smoke", "actuator=pd", cwd=tmp_path)
    assert res.returncode == 2 and "gcpo gen-reference" in res.stderr
    res = gcpo("train", "resume=nowhere", cwd=tmp_path)
    assert res.returncode == 2 and "resume" in res.stderr
    assert not (tmp_path / "outputs").exists()


def _learning_benchmark():
    """benchmarks/slow/learning.py as a module (it is a script, not part of the package)."""
    spec = importlib.util.spec_from_file_location("learning", REPO / "benchmarks/slow/learning.py")
    learning = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(learning)
    return learning


def test_the_learning_benchmark_picks_a_policy_at_the_walking_bar_before_fewer_falls():
    """benchmarks/slow/learning.py ``rank``: candidates of three real runs (BENCHMARKS.md
    "Learning", 2026-12-24) and made-up ones at the edges. Issue 18's bar (no tracking fall, two
    feet >= 99 %, RMS <= 0.10) comes before the falls under the delays and the weak knee; among
    those at it the falls, then the two feet, then the RMS."""
    learning = _learning_benchmark()

    def score(tracking: int, falls: int, feet: float, rms: float) -> dict:
        return {"tracking_falls": tracking, "falls": falls, "two_feet_pct": feet,
                "worst_settled_rms": rms}  # fmt: skip

    robust24_s0 = {
        "eval_448000.pt": score(0, 1, 99.78, 0.1338),
        "eval_704000.pt": score(0, 1, 98.96, 0.1118),
        "eval_960000.pt": score(0, 3, 99.99, 0.1235),
        "eval_1036800.pt": score(0, 7, 99.95, 0.0966),  # the only one at the bar
    }
    robust16_s1 = {
        "eval_768000.pt": score(0, 3, 99.02, 0.053),
        "eval_1280000.pt": score(0, 1, 99.35, 0.096),  # at the bar, fewest falls
        "eval_1344000.pt": score(0, 3, 98.92, 0.053),
        "eval_1356800.pt": score(0, 8, 99.75, 0.065),
    }
    edges = {
        "fell_in_tracking.pt": score(1, 1, 99.9, 0.05),
        "few_feet.pt": score(0, 0, 98.99, 0.05),  # fewer falls, but under the two-feet bar
        "at_the_rms.pt": score(0, 2, 99.0, 0.10),  # the bar's own edges count as at it
    }
    ties = {"a.pt": score(0, 2, 99.5, 0.09), "b.pt": score(0, 2, 99.5, 0.08)}
    none_at_bar = {  # 12 of 16 weak, seed 0: the falls, then the two-feet bar
        "eval_128000.pt": score(0, 4, 99.33, 0.123),
        "eval_640000.pt": score(0, 7, 99.73, 0.114),
        "more_falls.pt": score(0, 5, 98.0, 0.101),
        "equal_falls.pt": score(0, 4, 98.5, 0.101),
    }
    for scores, best in ((robust24_s0, "eval_1036800.pt"), (robust16_s1, "eval_1280000.pt"),
                         (edges, "at_the_rms.pt"), (ties, "b.pt"),
                         (none_at_bar, "eval_128000.pt")):  # fmt: skip
        assert min(scores, key=lambda name: learning.rank(scores[name])) == best


def test_the_learning_benchmark_evaluates_the_teacher_it_recorded_from():
    """benchmarks/slow/learning.py ``teacher_overrides``: a ``controller.*`` reference override
    changes the teacher, so the baseline evaluated beside the policy must carry it (the duty-0.535
    runs of 2026-12-25 had been compared with the trot at its own duty 0.52); the data's other
    overrides are not the controller's."""
    learning = _learning_benchmark()
    recipe = ["experiment=reference_robust", "gen_reference.num_envs=24", "controller.duty=0.535"]
    assert learning.teacher_overrides("trot_adaptive_height", recipe) == [
        "controller=trot_adaptive_height",
        "controller.duty=0.535",
    ]
    assert learning.teacher_overrides("trot_long_overlap", recipe[:2]) == [
        "controller=trot_long_overlap"
    ]


def test_trot_touchdowns_reads_a_landing_from_the_step_before_the_contact():
    """benchmarks/trot_touchdowns.py ``landings`` on a hand-made recording: one foot lands at
    step 3 (in the air at 2, down at 3) and another at step 2; the speeds are the landing feet's
    at steps 2 and 1, the peak the largest |q̈| of each landing leg's three joints on its
    touchdown step; a foot that stays down or in the air is no landing."""
    spec = importlib.util.spec_from_file_location(
        "trot_touchdowns", REPO / "benchmarks/trot_touchdowns.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    steps, envs = 5, 1
    contacts = np.zeros((steps, envs, 4), dtype=bool)
    contacts[3:, 0, 1] = True  # RF lands at step 3
    contacts[2:, 0, 2] = True  # LH lands at step 2
    contacts[:, 0, 0] = True  # LF down throughout: no landing
    foot_vel = np.zeros((steps, envs, 4, 3))
    foot_vel[2, 0, 1] = [0.3, 0.4, -0.6]  # RF before its contact: 0.5 along, 0.6 down
    foot_vel[1, 0, 2] = [0.0, 1.5, -0.2]  # LH: 1.5 along, 0.2 down
    foot_vel[3, 0, 1] = [9.0, 9.0, -9.0]  # after the contact: not read
    qdd = np.zeros((steps, envs, 12))
    qdd[3, 0, 3:6] = [100.0, -700.0, 50.0]  # RF's joints on its touchdown step
    qdd[2, 0, 6:9] = [0.0, 0.0, 1100.0]  # LH's
    qdd[3, 0, 0] = 5000.0  # LF, which did not land
    assert bench.landings(qdd, contacts, foot_vel) == {
        "down_m_s": 0.4,  # median of 0.6 and 0.2
        "along_m_s": 1.0,  # of 0.5 and 1.5
        "peak_qdd": 900,  # of 700 and 1100
    }
    assert bench.landings(qdd, np.ones_like(contacts), foot_vel) == {}


def test_trot_touchdowns_maps_violations_onto_the_half_gait_cycle():
    """``by_half_cycle`` on a hand-made recording: at clock phase 0.05 (LF+RH landed at 0, bin
    1 of 10) the RH knee and the LH hip are over the limit: a landing hind knee and a swinging
    hind HAA; at phase 0.55 (RF+LH landed at 0.5, bin 1) the LF knee: a swinging front knee; a
    joint under the limit counts nowhere, and rows with no count are left out."""
    spec = importlib.util.spec_from_file_location(
        "trot_touchdowns", REPO / "benchmarks/trot_touchdowns.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    clock = np.array([[0.05], [0.55]])  # (T, N)
    qdd = np.zeros((2, 1, 12))
    qdd[0, 0, 11] = 400.0  # RH_KFE
    qdd[0, 0, 6] = -350.0  # LH_HAA
    qdd[0, 0, 1] = 299.0  # LF_HFE, under the limit
    qdd[1, 0, 2] = 500.0  # LF_KFE
    one_in_bin_1 = [0, 1] + [0] * 8
    assert bench.by_half_cycle(qdd, clock, 300.0) == {
        "landing_hind_KFE": one_in_bin_1,
        "swinging_hind_HAA": one_in_bin_1,
        "swinging_front_KFE": one_in_bin_1,
    }


def test_trot_randomisation_falls_bins_the_episodes_by_torque_scale():
    """benchmarks/trot_randomisation_falls.py ``by_torque_scale``: [fallen, episodes] per bin,
    a bin's lower edge inside it and its upper edge in the next, 2.0 (the paper's top) in the
    last."""
    spec = importlib.util.spec_from_file_location(
        "trot_randomisation_falls", REPO / "benchmarks/trot_randomisation_falls.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    scale = np.array([0.5, 0.55, 0.6, 0.95, 2.0, 1.7])
    fell = np.array([True, True, False, False, True, False])
    assert bench.by_torque_scale(scale, fell) == {
        "[0.5, 0.6)": [2, 2],
        "[0.6, 0.7)": [0, 1],
        "[0.7, 0.8)": [0, 0],
        "[0.8, 1.0)": [0, 1],
        "[1.0, 1.5)": [0, 0],
        "[1.5, 2.0]": [1, 2],
    }
