"""Helpers of the fault suite: the CLI as a subprocess, the one-line error check, and a small
real training run (ideal PD drives: no fitted network needed)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

# a short PPO run: 4 envs x 32 steps per iteration, 12 iterations, last.pt every 2; no periodic
# evaluation (its environment steps would shift the faults these tests inject by step count)
TRAIN = (
    "train",
    "debug=smoke",
    "algo=ppo",
    "actuator=pd",
    "algo.schedule.outer_iterations=6",
    "algo.schedule.hard_iterations=0",
    "train.eval.every=0",
)


def gcpo(*args: str, cwd: Path, timeout: float = 240, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "gcpo_cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        **kwargs,
    )


def popen(*args: str, cwd: Path, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "gcpo_cli", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kwargs,
    )


def error_lines(stderr: str) -> list[str]:
    """stderr without PyBullet's build banner and warnings that are not ours."""
    return [ln for ln in stderr.splitlines() if ln.strip() and "pybullet build" not in ln]


def assert_one_line_error(res: subprocess.CompletedProcess, needle: str, code: int = 2) -> str:
    lines = error_lines(res.stderr)
    assert res.returncode == code, (res.returncode, res.stderr[-2000:])
    assert "Traceback" not in res.stderr, res.stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith("gcpo: error:"), lines
    assert needle in lines[0], lines[0]
    return lines[0]


def outputs_left(cwd: Path) -> list[Path]:
    """Files a failed command left in the working directory's outputs/ and data/."""
    return [p for d in ("outputs", "data") for p in (cwd / d).rglob("*") if p.is_file()]


def tiny_checkpoint(path: Path, **robot_changes) -> Path:
    """A real checkpoint file (save_checkpoint) of an untrained policy with small layers."""
    from gcpo_cli.hydra_app import resolved
    from gcpo_cli.hydra_configs import compose
    from gcpo_cli.rl.checkpoint import build_policy, save_checkpoint
    from gcpo_cli.robot import RobotDescription

    cfg = resolved(compose("train", ["actuator=pd"]))
    cfg["robot"].update(robot_changes)
    arch = {"actor_hidden": [16], "critic_hidden": [16], "init_std": 0.1}
    policy = build_policy(arch, RobotDescription.from_config(cfg["robot"]).nominal_q)
    save_checkpoint(path, {"policy": policy.state_dict()}, arch, cfg, {})
    return path
