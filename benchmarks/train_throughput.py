"""End-to-end `gcpo train algo=gcpo` throughput beside its environment and raw stepping, one run.

train: the real stage (subprocess, its own run directory in a temporary folder) with the
training configuration `gcpo train` uses by default (the actuator network, the paper's
randomisation, l_episode 200, the periodic evaluation every 10 policy iterations; 64
environments over 2 workers, as --num-envs and --workers), on a short Alg. 1 schedule: 3 guided
updates, 19 aCPPO and 1 hCPPO iterations. Its rate is the steady state of a run: the
environment steps of policy iterations 11-20 over the wall time between the ends of iterations
10 and 20 (from metrics.csv), one evaluation period with its evaluation's cost in it, whether
that runs in the stage's own process or in the background. Left out: the stage's start (the
first rollout's resets, the guided updates) and its end (the wait for the last evaluation),
which a real run of hundreds of iterations has once; the whole run's rate is reported beside it
(`train_whole_run_steps_per_s`).
env: the environment with the paper's randomisation and constraints on the same network and
engine, driven by the standing controller, nothing else (`env_throughput.env_rate`).
raw: the engine alone, static standing torques (`env_throughput.raw_rate`, or MuJoCo's with
`--sim mujoco`).
The network and the reference data are the smoke ones (`debug=smoke` of fit-actuator and
gen-reference): the step cost depends on the architecture, not the fit. Rounds alternate raw,
env and train; medians of the rates and of the per-round ratios train/env (the trainer's own
cost), env/raw (the environment's) and train/raw are reported. Prints one JSON line.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd
from env_throughput import env_rate, median_ratio, parser_with_run_args, raw_rate, setting
from mujoco_throughput import raw_mujoco_worker

NET = "data/actuator/anydrive.pt"  # fit-actuator debug=smoke's network, in the run folder


def gcpo(cwd: Path, *args: str) -> None:
    subprocess.run(
        [sys.executable, "-m", "gcpo_cli", *args], cwd=cwd, check=True, capture_output=True
    )


def train_rate(cwd: Path, sim: str, num_envs: int, workers: int, k: int) -> dict:
    batch = num_envs * 200  # x train.n_steps, the default l_episode
    gcpo(
        cwd,
        "train",
        "algo=gcpo",
        f"sim={sim}",
        f"train.num_envs={num_envs}",
        f"train.workers={workers}",
        "algo.schedule.outer_iterations=3",
        "algo.schedule.lambda_d=-2.0",  # alpha: 1, 1, e^-2 -> ceil(0.8647 * 21.9) = 19 aCPPO
        f"algo.schedule.c_max={int(21.9 * batch)}",
        "algo.schedule.s_max=20000",
        "algo.schedule.hard_iterations=1",
        f"algo.schedule.c_max_hard={batch}",
        f"hydra.run.dir=runs/{k}",
    )
    run = cwd / "runs" / str(k)
    summary = json.loads((run / "summary.json").read_text())
    m = pd.read_csv(run / "metrics.csv")
    wall = m[m["kind"] != "guided"].set_index("iteration")["wall_s"]
    return {
        "rate": 10 * batch / (wall[20] - wall[10]),
        "whole_run": summary["env_steps"] / summary["wall_s"],
        "steps": summary["env_steps"],
    }


def main() -> None:
    parser = parser_with_run_args(__doc__)
    parser.add_argument("--sim", choices=("pybullet", "mujoco"), default="pybullet")
    args = parser.parse_args()
    raw_worker = {"mujoco": raw_mujoco_worker}.get(args.sim)
    runs: dict[str, list[float]] = {"raw": [], "env": [], "train": [], "whole": []}
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        gcpo(cwd, "fit-actuator", "debug=smoke")
        gcpo(cwd, "gen-reference", "debug=smoke")
        extra = (f"sim={args.sim}", "actuator=net", f"actuator.path={cwd / NET}")
        for k in range(args.rounds):
            kw = {"worker": raw_worker} if raw_worker else {}
            runs["raw"].append(raw_rate(args.num_envs, args.workers, args.steps, **kw))
            runs["env"].append(env_rate(args.num_envs, args.workers, args.steps, extra))
            trained = train_rate(cwd, args.sim, args.num_envs, args.workers, k)
            runs["train"].append(trained["rate"])
            runs["whole"].append(trained["whole_run"])

    result = {
        "benchmark": "train_throughput",
        "sim": args.sim,
        "train_steps_per_s": round(statistics.median(runs["train"]), 1),
        "train_whole_run_steps_per_s": round(statistics.median(runs["whole"]), 1),
        "env_steps_per_s": round(statistics.median(runs["env"]), 1),
        "raw_sim_steps_per_s": round(statistics.median(runs["raw"]), 1),
        "train_over_env": median_ratio(runs, "train", "env"),
        "env_over_raw": median_ratio(runs, "env", "raw"),
        "train_over_raw": median_ratio(runs, "train", "raw"),
        "whole_run_over_env": median_ratio(runs, "whole", "env"),
        "env_steps_per_round": trained["steps"],
        **setting(args),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
