"""End-to-end `gcpo train algo=gcpo` throughput beside raw PyBullet stepping, in the same run.

train: the real stage (subprocess, its own run directory in a temporary folder) with the
actuator network and the paper's randomisation, N environments over W workers, l_episode 200;
a short Alg. 1 schedule (3 guided updates, 5 aCPPO and 1 hCPPO iterations). The rate is the
environment steps of the run over its wall time, guided and policy updates included. The
network and the reference data are the smoke ones (`debug=smoke` of fit-actuator and
gen-reference): the step cost depends on the architecture, not the fit.
raw: `env_throughput.raw_rate`, static standing torques and stepSimulation only.
Rounds alternate; medians are reported. Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from env_throughput import raw_rate, setting


def gcpo(cwd: Path, *args: str) -> None:
    subprocess.run(
        [sys.executable, "-m", "gcpo_cli", *args], cwd=cwd, check=True, capture_output=True
    )


def train_rate(cwd: Path, num_envs: int, workers: int, k: int) -> dict:
    batch = num_envs * 200
    gcpo(
        cwd,
        "train",
        "algo=gcpo",
        f"train.num_envs={num_envs}",
        f"train.workers={workers}",
        "train.n_steps=200",
        "algo.schedule.outer_iterations=3",
        "algo.schedule.lambda_d=-2.0",  # alpha: 1, 1, e^-2 -> ceil(0.865 * 5) = 5 aCPPO iterations
        f"algo.schedule.c_max={5 * batch}",
        "algo.schedule.s_max=20000",
        "algo.schedule.hard_iterations=1",
        f"algo.schedule.c_max_hard={batch}",
        f"hydra.run.dir=runs/{k}",
    )
    summary = json.loads((cwd / "runs" / str(k) / "summary.json").read_text())
    return {"rate": summary["env_steps"] / summary["wall_s"], "steps": summary["env_steps"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--steps", type=int, default=600, help="raw stepping steps per round")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        gcpo(cwd, "fit-actuator", "debug=smoke")
        gcpo(cwd, "gen-reference", "debug=smoke")
        raw, train = [], []
        for k in range(args.rounds):
            raw.append(raw_rate(args.num_envs, args.workers, args.steps))
            train.append(train_rate(cwd, args.num_envs, args.workers, k))
    rates = [t["rate"] for t in train]
    result = {
        "benchmark": "train_throughput",
        "train_steps_per_s": round(statistics.median(rates), 1),
        "raw_sim_steps_per_s": round(statistics.median(raw), 1),
        "ratio": round(statistics.median(t / r for t, r in zip(rates, raw, strict=True)), 3),
        "env_steps_per_round": train[0]["steps"],
        **setting(args),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
