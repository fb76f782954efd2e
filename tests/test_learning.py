"""A short learning test that can fail: the guided phase alone, on a small DART reference set,
gives a policy that walks closed loop where the untrained one stands.

Real stages end to end (gen-reference on the drive model, train algo=gcpo with one guided
update, no RL), then the policy alone drives the robot from a seeded start for 3 s at 0.5 m/s.
A broken guided update (wrong labels, a normaliser that does not match, a fit that does not
converge) leaves a policy that stands or falls, and this fails.
"""

from __future__ import annotations

import pytest
import torch
from conftest import configured
from test_cli import gcpo

from gcpo_cli.rl.checkpoint import build_policy, load_checkpoint, policy_from_checkpoint
from gcpo_cli.rl.evaluation import EvalParams, PeriodicEvaluation

SEA = ("actuator=sea", "seed=0")


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("learning")
    res = gcpo(
        "gen-reference",
        *SEA,
        "gen_reference.name=small",
        "gen_reference.num_envs=4",
        "gen_reference.schedule=[{command:[0.0,0.0,0.0],duration_s:0.5},"
        "{command:[0.5,0.0,0.0],duration_s:3.0}]",
        cwd=cwd,
    )
    assert res.returncode == 0, res.stderr
    res = gcpo(
        "train",
        *SEA,
        "algo=gcpo",
        "train.reference=data/reference/small.parquet",
        "train.num_envs=2",
        "train.workers=1",
        "train.eval.every=0",
        "algo.schedule.outer_iterations=1",
        "algo.schedule.hard_iterations=0",
        "algo.schedule.s_max=600000",  # 600 Adam steps of 1,000 pairs: ~40 passes
        "algo.guided.minibatch=1000",
        "hydra.run.dir=run",
        cwd=cwd,
    )
    assert res.returncode == 0, res.stderr
    return load_checkpoint(cwd / "run" / "checkpoints" / "last.pt")


def _walk(policy, plain: dict) -> dict:
    commands = ((0.5, 0.0, 0.0),)
    p = configured(
        EvalParams, "train", "train.eval", every=1, commands=commands, seconds=3.0, settle_s=1.0
    )
    evaluation = PeriodicEvaluation(plain, p)
    try:
        return evaluation(policy)
    finally:
        evaluation.close()


def test_the_guided_phase_alone_gives_a_policy_that_walks(clone):
    torch.set_num_threads(1)
    plain = clone["config"]
    walked = _walk(policy_from_checkpoint(clone), plain)
    untrained = build_policy(clone["arch"], clone["trainer"]["policy"]["action_offset"].numpy())
    stood = _walk(untrained.eval(), plain)
    assert stood["eval_falls"] == 0 and stood["eval_rms_forward_0.5_0_0"] > 0.45  # it stands
    assert walked["eval_falls"] == 0, walked
    assert walked["eval_rms_forward_0.5_0_0"] < 0.2, walked  # it walks at about 0.5 m/s
