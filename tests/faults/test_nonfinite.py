"""NaN/Inf in an observation, a reward, a cost or a gradient: training stops at that iteration,
naming the quantity, with the last good state as last.pt; evaluation marks such episodes and
leaves them out of its averages."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from faultlib import TRAIN

from gcpo_cli.env.batched import BatchedANYmalEnv
from gcpo_cli.env.factory import env_config
from gcpo_cli.evaluate import metrics
from gcpo_cli.hydra_configs import compose
from gcpo_cli.rl import ppo
from gcpo_cli.rl.checkpoint import load_checkpoint

BAD_ITERATION = 3  # 32 steps per iteration: environment step 100 falls in iteration 3


def _corrupt_step(quantity: str):
    original = BatchedANYmalEnv.step
    calls = {"n": 0}

    def step(self, actions):
        obs, reward, terminated, truncated, info = original(self, actions)
        calls["n"] += 1
        if calls["n"] == 32 * BAD_ITERATION + 5:
            if quantity == "observation":
                obs[1, 40] = np.nan
            elif quantity == "reward":
                reward[2] = np.inf
            else:
                info["costs"][0, 2] = np.nan
        return obs, reward, terminated, truncated, info

    return step


def _corrupt_gradient():
    original = ppo.loss_terms
    calls = {"n": 0}

    def loss_terms(*args, **kwargs):
        terms = original(*args, **kwargs)
        calls["n"] += 1
        if calls["n"] > 4 * BAD_ITERATION:  # 2 epochs x 2 minibatches per iteration
            terms["loss"] = terms["loss"] * torch.tensor(float("nan"))
        return terms

    return loss_terms


@pytest.mark.parametrize(
    ("quantity", "message"),
    [
        ("observation", "the observations ("),
        ("reward", "the rewards holds 1 NaN/Inf"),
        ("cost", "the costs (foot_region) holds 1 NaN/Inf"),
        ("gradient", "the gradient of"),
    ],
)
def test_training_stops_at_the_broken_iteration_and_keeps_the_last_good_state(
    quantity, message, tmp_path, monkeypatch, capsys
):
    from gcpo_cli.hydra_app import run_stage
    from gcpo_cli.stages import train

    if quantity == "gradient":
        monkeypatch.setattr(ppo, "loss_terms", _corrupt_gradient())
    else:
        monkeypatch.setattr(BatchedANYmalEnv, "step", _corrupt_step(quantity))
    monkeypatch.chdir(tmp_path)
    run = tmp_path / "run"
    with pytest.raises(SystemExit) as stopped:
        run_stage(
            "train", "gcpo train", train.run, train.validate, [*TRAIN[1:], f"hydra.run.dir={run}"]
        )
    assert stopped.value.code == 1
    err = capsys.readouterr().err
    assert f"training stopped at plan step {BAD_ITERATION}: " in err and message in err, err
    payload = load_checkpoint(run / "checkpoints" / "last.pt")
    assert payload["info"]["plan_index"] == BAD_ITERATION
    weights = payload["trainer"]["policy"]
    assert all(torch.isfinite(v).all() for v in weights.values() if v.is_floating_point())


def test_evaluation_marks_non_finite_episodes_and_leaves_them_out_of_the_averages():
    T, N = 20, 2
    rng = np.random.default_rng(0)
    steps = {
        "segment": np.zeros((T, N), int),
        "t": np.tile(np.arange(T)[:, None], (1, N)),
        "episode": np.tile([0, 1], (T, 1)),
        "since_spawn": np.tile(np.arange(T)[:, None], (1, N)),
        "command": np.tile([0.5, 0.0, 0.0], (T, N, 1)),
        "twist": rng.normal(0.5, 0.1, (T, N, 3)),
        "q": np.zeros((T, N, 12)),
        "qd": rng.normal(0, 1, (T, N, 12)),
        "qdd": rng.normal(0, 10, (T, N, 12)),
        "torque": rng.normal(0, 5, (T, N, 12)),
        "contacts": np.ones((T, N, 4), bool),
        "costs": np.zeros((T, N, 5)),
        "fell": np.zeros((T, N), bool),
    }
    steps["torque"][7, 1, 3] = np.nan  # one reading of instance 1's episode
    batch = SimpleNamespace(variant=np.zeros(N, int), replica=np.arange(N), steps=steps, dt=0.0025)
    scenario = SimpleNamespace(segments=[SimpleNamespace(command=np.array([0.5, 0, 0]), steps=T)])
    constraints = env_config(compose("evaluate", ["actuator=pd"])).constraints
    episodes, summary, overall = metrics.tables(batch, scenario, constraints, settle=0, spawn=0)
    assert list(episodes["non_finite"]) == [False, True]
    assert (
        overall["non_finite_episodes"].iloc[0] == 1 and summary["non_finite_episodes"].iloc[0] == 1
    )
    clean = steps["twist"][:, 0, 0] - 0.5
    assert overall["rms_forward"].iloc[0] == pytest.approx(np.sqrt(np.mean(clean**2)))
    torque = np.abs(steps["torque"][:, 0]).sum(-1).mean()
    assert overall["summed_torque_mean_nm"].iloc[0] == pytest.approx(torque)  # not NaN


def test_gcpo_evaluate_reports_the_marked_episode_and_averages_the_rest(tmp_path, monkeypatch):
    """The same through the stage: a NaN torque reading in one robot's episode."""
    import json

    import pandas as pd

    from gcpo_cli.hydra_app import run_stage
    from gcpo_cli.stages import evaluate

    original = BatchedANYmalEnv.step
    calls = {"n": 0}

    def step(self, actions):
        out = original(self, actions)
        calls["n"] += 1
        if calls["n"] == 100:
            out[4]["torque"][1, 3] = np.nan
        return out

    monkeypatch.setattr(BatchedANYmalEnv, "step", step)
    monkeypatch.chdir(tmp_path)
    run = tmp_path / "run"
    args = ["debug=smoke", "controller=trot", "actuator=pd", "evaluate.episodes=2"]
    run_stage(
        "evaluate",
        "gcpo evaluate",
        evaluate.run,
        evaluate.validate,
        [*args, f"hydra.run.dir={run}"],
    )
    episodes = pd.read_csv(run / "trot" / "tracking" / "episodes.csv")
    assert episodes["non_finite"].sum() == 1  # that episode alone
    results = json.loads((run / "summary.json").read_text())["results"]["trot"]["tracking"]
    assert results["non_finite_episodes"] == 1
    assert all(np.isfinite(v) for k, v in results.items() if k.startswith("rms_"))
