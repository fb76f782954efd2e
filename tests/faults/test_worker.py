"""A rollout worker that dies or whose simulator raises: the run stops with a clear message and a
valid checkpoint of the last finished step; it never hangs and never trains on a partial batch."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from faultlib import TRAIN, error_lines, popen

from gcpo_cli.env.factory import env_config
from gcpo_cli.env.workers import ProcessVectorEnv, WorkerError
from gcpo_cli.hydra_configs import compose
from gcpo_cli.rl.checkpoint import load_checkpoint


def _worker_pids(parent: int) -> list[int]:
    """The environment workers among ``parent``'s children (not multiprocessing's tracker)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent and "spawn_main" in cmdline and "resource_tracker" not in cmdline:
            found.append(int(entry.name))
    return found


def test_killed_worker_stops_training_with_a_message_and_the_last_good_checkpoint(tmp_path):
    """Deterministic by construction: the run is far longer than the test (it cannot finish
    before the kill lands), and the worker is looked up until it is there (its process may
    still be starting when the first metrics row appears)."""
    run = tmp_path / "run"
    long_run = [a for a in TRAIN if not a.startswith("algo.schedule.outer_iterations")]
    proc = popen(
        *long_run,
        "algo.schedule.outer_iterations=10000",
        "train.workers=2",
        "train.n_steps=64",
        f"hydra.run.dir={run}",
        cwd=tmp_path,
    )
    try:
        deadline = time.monotonic() + 180
        workers: list[int] = []
        while time.monotonic() < deadline and proc.poll() is None:
            if (run / "metrics.csv").exists():
                workers = _worker_pids(proc.pid)
                if workers:
                    break
            time.sleep(0.05)
        assert len(workers) == 1, (workers, proc.poll())
        os.kill(workers[0], signal.SIGKILL)
        _, stderr = proc.communicate(timeout=60)  # never hangs
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, stderr[-2000:]
    assert "Traceback" not in stderr, stderr[-2000:]
    lines = [ln for ln in error_lines(stderr) if ln.startswith("gcpo:")]
    assert len(lines) == 1, stderr[-2000:]
    assert "environment worker 1" in lines[0] and "died" in lines[0], lines[0]
    assert "discarded" in lines[0], lines[0]
    finished = len(pd.read_csv(run / "metrics.csv"))
    payload = load_checkpoint(run / "checkpoints" / "last.pt")
    assert payload["info"]["plan_index"] == finished  # every finished step, none of the broken one


def test_a_worker_whose_simulator_raises_is_reported_not_hung_on():
    cfg = env_config(compose("env_info", ["actuator=pd"]))
    env = ProcessVectorEnv(cfg, num_envs=4, workers=2)  # rows 2-3 live in worker 1
    try:
        env.reset(seed=0)
        with pytest.raises(WorkerError, match=r"worker 1 .* failed during 'push': \w+Error"):
            env.push(np.array([3]), np.zeros((1, 2)), np.array([0.1]))  # a force without z
        with pytest.raises(WorkerError, match="worker 1"):  # it is gone: every later call says so
            env.step(np.zeros((4, 12)))
    finally:
        env.close()


def test_a_worker_killed_between_calls_is_reported_at_the_next_send():
    """The race behind a once-flaky test: the worker dies after its last reply, before the
    parent's next command. Sending to its closed pipe raised a BrokenPipeError traceback; it is
    the same WorkerError as a death seen while waiting, whatever the command."""
    cfg = env_config(compose("env_info", ["actuator=pd"]))
    for call in ("set_curriculum", "step", "reset"):
        env = ProcessVectorEnv(cfg, num_envs=2, workers=2)
        try:
            env.reset(seed=0)
            proc = env._procs[0]
            os.kill(proc.pid, signal.SIGKILL)
            proc.join(timeout=10)
            assert not proc.is_alive()
            with pytest.raises(WorkerError, match="worker 1 .* died"):
                if call == "set_curriculum":
                    env.set_curriculum(0.5, 0.5)
                elif call == "step":
                    env.step(np.zeros((2, 12)))
                else:
                    env.reset(seed=1)
        finally:
            env.close()
