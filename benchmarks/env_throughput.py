"""Full environment vs raw PyBullet stepping of the same robot, both over every core.

raw: per process, K PyBullet worlds with the robot; each step applies the static standing torques
and calls stepSimulation, nothing else (robots re-placed in the standing state every 400 steps).
env: gymnasium.make_vec(num_envs=N, workers=W) with the paper's randomisation and constraints,
driven by the standing controller, so episodes run to the time limit unless eta fires.
Rounds alternate raw and env; the medians are reported. Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import statistics
import time

import numpy as np

OVERRIDES = ["randomization=paper", "constraints=paper", "randomization.noise_scale=0.25"]


def _raw_worker(n: int, steps: int, queue: mp.Queue) -> None:
    import pybullet

    from gcpo_cli.env.batched import BatchedANYmalEnv
    from gcpo_cli.env.factory import env_config
    from gcpo_cli.sim.pybullet_sim import _JOINT_LINKS, PyBulletSim

    # The standing state and its static joint torques, taken from a settled PD hold: applied
    # open loop they keep the robot standing for a second, so it is re-placed every 400 steps.
    cfg = env_config(overrides=["randomization=none"])
    settle = BatchedANYmalEnv(cfg, 1, autoreset=False)
    settle.reset(seed=0)
    for _ in range(800):
        settle.step(cfg.robot.nominal_q[None])
    s, hold = settle.state, settle.torque[0].tolist()
    settle.close()
    sim = PyBulletSim(n, cfg.robot, cfg.foot_friction, cfg.ground_friction)
    ids = np.arange(n)
    sim.set_gravity(ids, np.tile([0.0, 0.0, -cfg.gravity], (n, 1)))
    sim.set_time_step(ids, np.full(n, cfg.control_dt))
    state = [np.repeat(x, n, axis=0) for x in (s.base_pos, s.base_quat, s.q)]
    zeros = np.zeros((n, 3))
    clients, bodies = sim._clients, sim._bodies
    start = time.perf_counter()
    for t in range(steps):
        if t % 400 == 0:
            sim.reset_state(ids, state[0], state[1], zeros, zeros, state[2], np.zeros((n, 12)))
        for i, c in enumerate(clients):
            pybullet.setJointMotorControlArray(
                bodies[i], _JOINT_LINKS, pybullet.TORQUE_CONTROL, forces=hold, physicsClientId=c
            )
            pybullet.stepSimulation(physicsClientId=c)
    queue.put(n * steps / (time.perf_counter() - start))
    sim.close()


def raw_rate(num_envs: int, workers: int, steps: int, worker=_raw_worker) -> float:
    """Summed steps/s of ``worker`` (n, steps, queue) run in ``workers`` processes at once."""
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    sizes = [num_envs // workers + (w < num_envs % workers) for w in range(workers)]
    procs = [ctx.Process(target=worker, args=(n, steps, queue)) for n in sizes]
    for p in procs:
        p.start()
    rates = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    return sum(rates)


def env_rate(num_envs: int, workers: int, steps: int, extra: tuple[str, ...] = ()) -> float:
    """Steps/s of the full environment under OVERRIDES + ``extra``, holding the standing pose."""
    import gymnasium as gym

    import gcpo_cli
    from gcpo_cli.env.factory import env_config

    overrides = [*OVERRIDES, *extra]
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


def median_ratio(runs: dict[str, list[float]], a: str, b: str) -> float:
    """The median over rounds of ``runs[a] / runs[b]``, each round's rates taken together."""
    return round(statistics.median(x / y for x, y in zip(runs[a], runs[b], strict=True)), 3)


def setting(args: argparse.Namespace) -> dict:
    """What every benchmark line reports about how and where it ran."""
    return {
        "num_envs": args.num_envs,
        "workers": args.workers,
        "rounds": args.rounds,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }


def parser_with_run_args(doc: str | None) -> argparse.ArgumentParser:
    """The run setting every throughput benchmark takes: instances, workers, steps, rounds."""
    parser = argparse.ArgumentParser(description=doc)
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--rounds", type=int, default=3)
    return parser


def main() -> None:
    args = parser_with_run_args(__doc__).parse_args()
    runs: dict[str, list[float]] = {"raw": [], "env": []}
    for _ in range(args.rounds):
        runs["raw"].append(raw_rate(args.num_envs, args.workers, args.steps))
        runs["env"].append(env_rate(args.num_envs, args.workers, args.steps))
    result = {
        "benchmark": "env_throughput",
        "env_steps_per_s": round(statistics.median(runs["env"]), 1),
        "raw_sim_steps_per_s": round(statistics.median(runs["raw"]), 1),
        "ratio": median_ratio(runs, "env", "raw"),
        **setting(args),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
