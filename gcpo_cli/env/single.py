"""A single environment with the plain ``gymnasium.Env`` API, over a batch of one."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from gcpo_cli.env.batched import BatchedANYmalEnv, action_space, observation_space
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES, EnvConfig


class ANYmalVelocityEnv(gym.Env):
    """``gcpo/ANYmalVelocity-v0``: the constrained velocity-tracking MDP of the paper."""

    metadata = {"render_modes": []}
    cost_names = KAPPA_NAMES
    eta_names = ETA_NAMES

    def __init__(self, cfg: EnvConfig) -> None:
        self.cfg = cfg
        self.observation_space = observation_space()
        self.action_space = action_space(cfg)
        self.batch = BatchedANYmalEnv(cfg, 1, autoreset=False)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        obs, _ = self.batch.reset(seed=seed)
        return obs[0], {}

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, infos = self.batch.step(np.asarray(action)[None])
        info: dict[str, Any] = {
            "costs": infos["costs"][0],
            "reward_terms": {k: float(v[0]) for k, v in infos["reward_terms"].items()},
            "eta": infos["eta"][0],
            "termination_cause": infos["termination_cause"][0],
            "torque": infos["torque"][0],
            "contacts": infos["contacts"][0],
        }
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def set_curriculum(self, noise_scale: float | None = None, reward_scale: float | None = None):
        self.batch.set_curriculum(noise_scale, reward_scale)

    def close(self) -> None:
        self.batch.close()
