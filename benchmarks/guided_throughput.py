"""The guided update's rate beside the bare network steps it is made of, one run.

A walk run (`experiment=walk_omni`, the shipped recipe) spends more than half of its wall time
in GuidedPolicyUpdate: minibatches of 4,096 reference pairs drawn from ~960 k, start pairs
weighted, observation noise on the states (`algo.guided.obs_noise`), one Adam step of the actor
on each. guided: the real `guided_update` (`algo=gcpo`'s guided config, `train`'s policy) on a
reference set of `--pairs` pairs shaped like a walk run's (Gaussian states, episodes of 2,000
steps, the first 40 steps of each start pairs, the paper's randomisation's observation noise
times `--obs-noise`), its held-out MSEs included. bare: as many Adam steps of the same network
on minibatches drawn beforehand, the network's own cost. Rounds alternate; medians of the pair
rates and of the per-round ratio guided/bare (1: the data costs nothing). Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np
import torch

from gcpo_cli.env.factory import env_config
from gcpo_cli.env.protocol import OBS_DIM
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose, from_group
from gcpo_cli.rl.checkpoint import build_policy
from gcpo_cli.rl.guided import GuidedParams, ReferencePool, guided_update, pair_weights
from gcpo_cli.rl.trainer import torch_threads

EPISODE = 2000  # steps per episode of the reference set (5 s)
START = 40  # its first steps: the pairs the start weighting draws more often (0.1 s)


def reference_set(pairs: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """States, labels, episode keys and steps since the start, of ``pairs`` pairs."""
    obs = rng.standard_normal((pairs, OBS_DIM), dtype=np.float32)
    actions = rng.standard_normal((pairs, 12), dtype=np.float32)
    since_start = np.arange(pairs) % EPISODE
    return obs, actions, np.arange(pairs) // EPISODE, since_start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--pairs", type=int, default=960_000)  # the shipped run's reference set
    parser.add_argument("--steps", type=int, default=150, help="Adam steps per round")
    parser.add_argument("--obs-noise", type=float, default=0.3)  # the shipped recipe's
    parser.add_argument("--threads", type=int, default=2)  # train.update_threads: the workers
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    cfg = resolved(compose("train", ["algo=gcpo", "actuator=pd"]))  # the drives play no part
    env_cfg = env_config(cfg)
    params = from_group(GuidedParams, cfg["algo"]["guided"], "algo.guided")
    rng = np.random.default_rng(0)
    obs, actions, episodes, since_start = reference_set(args.pairs, rng)
    far = np.full(args.pairs, 10**9)
    weights = pair_weights(np.where(since_start < START, since_start, far), far, params, 0.0025)
    noise = args.obs_noise * np.asarray(env_cfg.randomization.obs_std)
    pool = ReferencePool(obs, actions, rng, episodes, params.val_fraction, weights, noise)
    policy = build_policy(cfg["policy"], env_cfg.robot.nominal_q)
    optimizer = torch.optim.Adam(policy.actor.parameters(), lr=params.lr)
    size = params.minibatch
    drawn = [tuple(torch.as_tensor(a) for a in pool.minibatch(size)) for _ in range(args.steps)]

    def bare() -> None:
        for x, target in drawn:
            loss = ((policy.mean(x) - target) ** 2).sum(-1).mean()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()

    runs: dict[str, list[float]] = {"guided": [], "bare": []}
    with torch_threads(args.threads):
        guided_update(policy, optimizer, pool, size * 10, params)  # warm: normaliser, caches
        for _ in range(args.rounds):
            start = time.perf_counter()
            guided_update(policy, optimizer, pool, size * args.steps, params)
            runs["guided"].append(size * args.steps / (time.perf_counter() - start))
            start = time.perf_counter()
            bare()
            runs["bare"].append(size * args.steps / (time.perf_counter() - start))
    ratios = [g / b for g, b in zip(runs["guided"], runs["bare"], strict=True)]
    result = {
        "benchmark": "guided_throughput",
        "guided_pairs_per_s": round(statistics.median(runs["guided"]), 1),
        "bare_pairs_per_s": round(statistics.median(runs["bare"]), 1),
        "guided_over_bare": round(statistics.median(ratios), 3),
        "ms_per_guided_step": round(1e3 * size / statistics.median(runs["guided"]), 2),
        "pairs": args.pairs,
        "minibatch": size,
        "obs_noise": args.obs_noise,
        "threads": args.threads,
        "rounds": args.rounds,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
