"""Learning benchmark (slow, not CI): gcpo vs cppo vs ppo on the forward-velocity task.

Every algorithm gets the same seed, the same environments (actuator network, the paper's
randomisation, a constant 0.5 m/s forward command) and the same Alg. 1 schedule, hence the same
environment-step budget (gcpo spends part of it on guided updates instead). From each run's
metrics.csv: the environment steps until an iteration tracks 0.5 m/s with an RMS error <= 0.15
m/s without a termination, and the last iteration's kappa violation rates (joint speed > 15
rad/s, joint acceleration > 300 rad/s^2), measured on the training rollouts (stochastic policy,
training noise). Writes curves (steps vs tracking error, reward, violation rates) to
``<out>/learning.png`` and prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pandas as pd

MACHINE = f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}"
TASK = ["task=forward", "task.command.forward=[0.5,0.5]"]


def gcpo(cwd: Path, *args: str) -> None:
    subprocess.run([sys.executable, "-m", "gcpo_cli", *args], cwd=cwd, check=True)


def steps_to_track(m: pd.DataFrame, threshold: float) -> int | None:
    ok = m[(m["tracking_rms_forward"] <= threshold) & (m["terminations"] == 0)]
    return int(ok["env_steps"].iloc[0]) if len(ok) else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("outputs/bench/learning"))
    parser.add_argument("--net", type=Path, default=None, help="fitted actuator network (.pt)")
    parser.add_argument("--algos", default="gcpo,cppo,ppo")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--outer-iterations", type=int, default=16)
    parser.add_argument("--c-max", type=int, default=128000)
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    net = args.net.resolve() if args.net else out / "data" / "actuator" / "anydrive.pt"
    if not net.exists():
        gcpo(out, "fit-actuator")
    reference = out / "data" / "reference" / "forward.parquet"
    if not reference.exists():
        gcpo(
            out,
            "gen-reference",
            "gen_reference.name=forward",
            "gen_reference.num_envs=8",
            "gen_reference.schedule=[{command:[0.5,0.0,0.0],duration_s:20.0}]",
        )
    results, curves = {}, {}
    for algo in args.algos.split(","):
        run = out / "runs" / algo
        gcpo(
            out,
            "train",
            f"algo={algo}",
            *TASK,
            f"seed={args.seed}",
            f"actuator.path={net}",
            f"train.reference={reference}",
            f"train.num_envs={args.num_envs}",
            f"train.workers={args.workers}",
            f"algo.schedule.outer_iterations={args.outer_iterations}",
            f"algo.schedule.c_max={args.c_max}",
            f"hydra.run.dir={run}",
        )
        m = pd.read_csv(run / "metrics.csv")
        m = m[m["kind"] != "guided"]
        curves[algo] = m
        last = m.iloc[-1]
        results[algo] = {
            "env_steps": int(last["env_steps"]),
            "wall_s": round(float(last["wall_s"]), 1),
            "steps_to_track_0.15": steps_to_track(m, 0.15),
            "final_tracking_rms_forward": round(float(last["tracking_rms_forward"]), 4),
            "final_reward_mean": round(float(last["reward_mean"]), 4),
            "final_violation_joint_speed": float(last["violation_rate_joint_speed"]),
            "final_violation_joint_acceleration": float(last["violation_rate_joint_acceleration"]),
            "final_terminations": int(last["terminations"]),
        }
    _plot(curves, out / "learning.png")
    print(
        json.dumps(
            {
                "benchmark": "learning",
                "results": results,
                "seed": args.seed,
                "machine": MACHINE,
                "figure": str(out / "learning.png"),
            }
        )
    )


def _plot(curves: dict[str, pd.DataFrame], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("tracking_rms_forward", "forward tracking RMS (m/s)"),
        ("reward_mean", "reward / step"),
        ("violation_rate_joint_speed", "joint speed violations"),
        ("violation_rate_joint_acceleration", "joint acc. violations"),
    ]
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.5))
    for ax, (col, label) in zip(axes, panels, strict=True):
        for algo, m in curves.items():
            ax.plot(m["env_steps"] / 1e6, m[col], label=algo)
        ax.set(xlabel="environment steps (M)", ylabel=label)
    axes[0].axhline(0.15, color="k", lw=0.5, ls="--")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
