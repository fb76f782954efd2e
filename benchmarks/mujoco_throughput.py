"""MuJoCo beside PyBullet: raw stepping and the full environment, same robot, same run.

raw: per process, K worlds of the robot in the standing state, each step applying the static
standing torques and stepping the engine, nothing else (robots re-placed every 400 steps).
env: gymnasium.make_vec(num_envs=N, workers=W, sim=<engine>) with the paper's randomisation
and constraints, holding the standing pose. Rounds alternate the four measurements; medians
are reported, with env/raw per engine and mujoco/pybullet for each. Prints one JSON line.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import statistics
import time

import numpy as np
from env_throughput import env_rate, median_ratio, parser_with_run_args, raw_rate, setting


def raw_mujoco_worker(n: int, steps: int, queue: mp.Queue) -> None:
    import mujoco

    from gcpo_cli.env.batched import BatchedANYmalEnv
    from gcpo_cli.env.factory import env_config

    cfg = env_config(overrides=["randomization=none", "sim=mujoco"])
    settle = BatchedANYmalEnv(cfg, n, autoreset=False)
    settle.reset(seed=0)
    for _ in range(800):
        settle.step(np.tile(cfg.robot.nominal_q, (n, 1)))
    hold = settle.torque.copy()
    sim = settle.sim
    snapshot = [(d.qpos.copy(), d.qvel.copy()) for d in sim._data]
    start = time.perf_counter()
    for t in range(steps):
        for i, (m, d) in enumerate(zip(sim._models, sim._data, strict=True)):
            if t % 400 == 0:
                d.qpos[:], d.qvel[:] = snapshot[i]
            d.ctrl[:] = hold[i]
            mujoco.mj_step(m, d)
    queue.put(n * steps / (time.perf_counter() - start))
    settle.close()


def main() -> None:
    args = parser_with_run_args(__doc__).parse_args()
    runs: dict[str, list[float]] = {k: [] for k in ("raw_pb", "env_pb", "raw_mj", "env_mj")}
    for _ in range(args.rounds):
        runs["raw_pb"].append(raw_rate(args.num_envs, args.workers, args.steps))
        runs["env_pb"].append(env_rate(args.num_envs, args.workers, args.steps))
        runs["raw_mj"].append(raw_rate(args.num_envs, args.workers, args.steps, raw_mujoco_worker))
        runs["env_mj"].append(env_rate(args.num_envs, args.workers, args.steps, ("sim=mujoco",)))

    result = {
        "benchmark": "mujoco_throughput",
        "pybullet_raw_steps_per_s": round(statistics.median(runs["raw_pb"]), 1),
        "pybullet_env_steps_per_s": round(statistics.median(runs["env_pb"]), 1),
        "mujoco_raw_steps_per_s": round(statistics.median(runs["raw_mj"]), 1),
        "mujoco_env_steps_per_s": round(statistics.median(runs["env_mj"]), 1),
        "pybullet_env_over_raw": median_ratio(runs, "env_pb", "raw_pb"),
        "mujoco_env_over_raw": median_ratio(runs, "env_mj", "raw_mj"),
        "mujoco_over_pybullet_raw": median_ratio(runs, "raw_mj", "raw_pb"),
        "mujoco_over_pybullet_env": median_ratio(runs, "env_mj", "env_pb"),
        **setting(args),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
