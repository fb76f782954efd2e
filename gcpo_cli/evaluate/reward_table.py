"""Each reward term's value per step for a standing robot and for the trot controller.

The reward's coefficients and kernel scales are this project's (the paper gives none); they are
chosen so that walking pays. This measures it: the same environment and command, once with the
joints held at the nominal stance and once driven by the trot controller, each term averaged
over the steps after ``settle_s``, penalties at full weight (k_c = 1). The README's reward table
is this function's output (``python benchmarks/reward_terms.py``), and a test checks that the
trot earns more than standing.
"""

from __future__ import annotations

import numpy as np

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.factory import env_config, make_vector_env


def per_term(
    plain: dict,
    agent: str,
    command: tuple[float, float, float],
    seconds: float,
    settle_s: float,
    num_envs: int = 2,
    seed: int = 0,
) -> dict[str, float]:
    """Mean per-step value of every reward term (and ``total``) for ``agent`` in
    {"stand", "trot"} at ``command``; ``falls`` counts the episodes that ended."""
    plain = {**plain, "task": {**plain["task"], "max_episode_steps": 10**7, "resample_s": None}}
    cfg = env_config(plain)
    env = make_vector_env(num_envs, cfg)
    trot = TrotController.for_env(cfg, num_envs, TrotParams.from_config(plain["controller"]))
    commands = np.tile(command, (num_envs, 1))
    obs, _ = env.reset(seed=seed, options={"command": commands})
    env.set_curriculum(reward_scale=1.0)
    sums: dict[str, float] = {}
    steps, settle, falls = (
        int(round(seconds / cfg.control_dt)),
        int(round(settle_s / cfg.control_dt)),
        0,
    )
    for t in range(steps):
        action = trot.act(obs) if agent == "trot" else np.tile(cfg.robot.nominal_q, (num_envs, 1))
        obs, reward, terminated, truncated, info = env.step(action)
        falls += int(terminated.sum())
        if (terminated | truncated).any():
            ids = np.flatnonzero(terminated | truncated)
            trot.reset(ids)
            env.set_command(commands)
            obs[ids, -3:] = command
        if t >= settle:
            for k, v in info["reward_terms"].items():
                sums[k] = sums.get(k, 0.0) + float(np.mean(v))
            sums["total"] = sums.get("total", 0.0) + float(np.mean(reward))
    env.close()
    out = {k: v / (steps - settle) for k, v in sums.items()}
    out["falls"] = float(falls)
    return out
