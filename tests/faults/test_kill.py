"""SIGKILL of ``gcpo train`` at random moments: nothing finished is lost beyond one checkpoint
interval, no checkpoint is ever half-written, and metrics.csv comes back whole after resume."""

from __future__ import annotations

import signal
import time

import numpy as np
import pandas as pd
from faultlib import TRAIN, gcpo, popen

from gcpo_cli.rl.checkpoint import load_checkpoint

EVERY = 2  # train.checkpoint_every: policy iterations between last.pt writes
# a plan long enough that each attempt is still running when its kill lands (a smoke iteration
# takes ~75 ms with persistent environments: at 12 steps an attempt could finish first)
OUTER = 40
STEPS = 2 * OUTER  # two PPO iterations per outer iteration in the smoke schedule


def _rows(run) -> int:
    try:
        return len(pd.read_csv(run / "metrics.csv"))
    except (FileNotFoundError, pd.errors.EmptyDataError):
        return 0


def test_sigkill_at_random_moments_then_resume_loses_at_most_one_interval(tmp_path):
    run = tmp_path / "run"
    args = (
        *(a for a in TRAIN if not a.startswith("algo.schedule.outer_iterations")),
        f"algo.schedule.outer_iterations={OUTER}",
        f"train.checkpoint_every={EVERY}",
        "resume=own",
        f"hydra.run.dir={run}",
    )
    rng = np.random.default_rng(7)
    kills = 0
    for _ in range(3):
        before = _rows(run)
        proc = popen(*args, cwd=tmp_path)
        deadline = time.monotonic() + 120
        while _rows(run) <= before and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)  # until this attempt has finished a step of its own
        time.sleep(rng.uniform(0.0, 0.6))
        if proc.poll() is not None:
            break  # it finished before the kill landed
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=30)
        kills += 1
        done = _rows(run)
        last = run / "checkpoints" / "last.pt"
        saved = 0  # killed before the first checkpoint: resume=own starts afresh
        if last.exists():
            saved = load_checkpoint(last)["info"]["plan_index"]  # weights_only; never torn
        assert done - saved <= EVERY, (done, saved)  # lost: at most one checkpoint interval
        metrics = pd.read_csv(run / "metrics.csv")
        assert list(metrics["plan_index"]) == list(range(len(metrics)))  # whole rows, in order
    assert kills >= 2
    res = gcpo(*args, cwd=tmp_path)  # the same command again: resumes and finishes
    assert res.returncode == 0, res.stderr[-2000:]
    assert not list(run.glob("checkpoints/.*"))  # a kill's stray temporary files are cleared
    metrics = pd.read_csv(run / "metrics.csv")
    assert list(metrics["plan_index"]) == list(range(STEPS))  # no duplicated or torn rows
    assert metrics.notna()["reward_mean"].all()
    assert load_checkpoint(run / "checkpoints" / "last.pt")["info"]["plan_index"] == STEPS
