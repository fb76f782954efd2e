"""Environment step rate on the actuator network (actuator=net) against the ideal PD (pd).

Both run the same batched environment (N instances over W worker processes, the paper's
randomisation and constraints) driven by the standing targets; rounds alternate pd and net and
the medians are reported, with their ratio (the network's cost shows as net/pd < 1). The network
is ``--net`` if given, else a small one fitted first with ``gcpo fit-actuator debug=smoke`` in a
temporary directory: the step cost depends on the architecture, which is the default one.
Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

OVERRIDES = ["randomization=paper", "constraints=paper", "randomization.noise_scale=0.25"]


def env_rate(actuator: list[str], num_envs: int, workers: int, steps: int) -> float:
    import gymnasium as gym

    import gcpo_cli
    from gcpo_cli.env.factory import env_config

    overrides = OVERRIDES + actuator
    env = gym.make_vec(gcpo_cli.ENV_ID, num_envs=num_envs, workers=workers, overrides=overrides)
    nominal = np.tile(env_config(overrides=overrides).robot.nominal_q, (num_envs, 1))
    env.reset(seed=0)
    for _ in range(50):  # warm up: workers started, robots settled
        env.step(nominal)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(nominal)
    rate = num_envs * steps / (time.perf_counter() - start)
    env.close()
    return rate


def fitted_network(tmp: Path) -> Path:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "gcpo_cli",
            "fit-actuator",
            "debug=smoke",
            "fit_actuator.name=bench",
        ],
        cwd=tmp,
        check=True,
        capture_output=True,
    )
    return tmp / "data" / "actuator" / "bench.pt"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--net", type=Path, default=None, help="a fitted network (.pt)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        net = args.net.resolve() if args.net else fitted_network(Path(tmp))
        pd, nn = [], []
        for _ in range(args.rounds):
            pd.append(env_rate(["actuator=pd"], args.num_envs, args.workers, args.steps))
            nn.append(
                env_rate(
                    ["actuator=net", f"actuator.path={net}"],
                    args.num_envs,
                    args.workers,
                    args.steps,
                )
            )
    result = {
        "benchmark": "actuator_net",
        "pd_env_steps_per_s": round(statistics.median(pd), 1),
        "net_env_steps_per_s": round(statistics.median(nn), 1),
        "ratio_net_to_pd": round(statistics.median(n / p for n, p in zip(nn, pd, strict=True)), 3),
        "num_envs": args.num_envs,
        "workers": args.workers,
        "rounds": args.rounds,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
