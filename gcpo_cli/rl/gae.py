"""Generalised advantage estimation (Schulman et al. 2016), for the reward and every cost.

Arrays are (T, N, ...) over rollout steps and environments. ``next_values`` holds V(s_{t+1})
for every step; at a time-limit truncation it must be the value of the final observation of
the finished episode (bootstrapping), and it is ignored at a termination, whose future is 0.
"""

from __future__ import annotations

import numpy as np


def gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    terminated: np.ndarray,
    truncated: np.ndarray,
    gamma: float,
    lam: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(advantages, returns = advantages + values), same shapes as ``rewards``."""
    extra = (1,) * (rewards.ndim - 2)  # broadcast flags over trailing cost dimensions
    alive = 1.0 - terminated.reshape(terminated.shape + extra).astype(float)
    cont = 1.0 - (terminated | truncated).reshape(terminated.shape + extra).astype(float)
    delta = rewards + gamma * alive * next_values - values
    adv = np.zeros_like(delta)
    running = np.zeros_like(delta[0])
    for t in range(len(rewards) - 1, -1, -1):
        running = delta[t] + gamma * lam * cont[t] * running
        adv[t] = running
    return adv, adv + values
