"""One rollout of N environments over T steps in preallocated arrays, and its batch for PPO."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from gcpo_cli.rl.eta import discard_after_violation
from gcpo_cli.rl.gae import gae


class Rollout:
    def __init__(self, steps: int, n: int, obs_dim: int, act_dim: int, n_costs: int) -> None:
        self.steps, self.n = steps, n
        self.obs = np.zeros((steps, n, obs_dim), dtype=np.float32)
        self.next_obs = np.zeros((steps, n, obs_dim), dtype=np.float32)  # final obs where done
        self.actions = np.zeros((steps, n, act_dim), dtype=np.float32)
        self.rewards = np.zeros((steps, n))
        self.costs = np.zeros((steps, n, n_costs))
        self.terminated = np.zeros((steps, n), dtype=bool)
        self.truncated = np.zeros((steps, n), dtype=bool)

    def add(self, t: int, obs, actions, reward, costs, terminated, truncated, next_obs) -> None:
        self.obs[t], self.actions[t], self.rewards[t], self.costs[t] = obs, actions, reward, costs
        self.terminated[t], self.truncated[t], self.next_obs[t] = terminated, truncated, next_obs


@dataclass
class SampleBatch:
    """The kept samples, flattened, as tensors."""

    obs: torch.Tensor
    actions: torch.Tensor
    logp: torch.Tensor  # log-probability under the policy that is being updated (pi_k)
    advantages: torch.Tensor  # normalised: (A - mean) / advantage_std
    returns: torch.Tensor  # (B, 1 + n_costs)
    cost_advantages: torch.Tensor  # (B, n_costs), centred, in cost units (hCPPO's g_i needs them)
    mean_costs: torch.Tensor  # (n_costs,) mean cost per step of pi_k on this batch
    kept: float  # share of the collected steps kept after the eta discard
    discarded: int
    advantage_std: float  # the reward advantages' std the surrogate was divided by


@torch.no_grad()
def make_batch(
    r: Rollout, policy, gamma: float, lam: float, max_discard: int, terminal_reward: float
) -> SampleBatch:
    """eta discard, then values and GAE for the reward and every cost, then flatten."""
    violating = (r.costs > 0).any(axis=2)
    keep, terminal = discard_after_violation(r.terminated, violating, r.truncated, max_discard)
    rewards = r.rewards + terminal_reward * terminal
    terminated = (r.terminated & keep) | terminal
    truncated = r.truncated & keep
    obs = torch.as_tensor(r.obs.reshape(-1, r.obs.shape[-1]))
    values = policy.values(obs).numpy().reshape(r.steps, r.n, -1)
    next_values = np.empty_like(values)
    next_values[:-1] = values[1:]
    done = r.terminated | r.truncated
    done[-1] = True  # the rollout's last step: bootstrap from the observation after it
    rows = np.flatnonzero(done.reshape(-1))
    final = torch.as_tensor(r.next_obs.reshape(-1, r.obs.shape[-1])[rows])
    nv = next_values.reshape(r.steps * r.n, -1)
    nv[rows] = policy.values(final).numpy()
    truncated = truncated.copy()
    truncated[-1] |= ~terminated[-1]
    signal = np.concatenate([rewards[..., None], r.costs], axis=2)
    adv, returns = gae(signal, values, nv.reshape(values.shape), terminated, truncated, gamma, lam)
    flat = keep.reshape(-1)
    adv, returns = adv.reshape(-1, adv.shape[-1])[flat], returns.reshape(-1, adv.shape[-1])[flat]
    obs_kept = obs[torch.as_tensor(flat)]
    actions = torch.as_tensor(r.actions.reshape(-1, r.actions.shape[-1])[flat])
    logp = policy.distribution(obs_kept).log_prob(actions).sum(-1)
    a = adv[:, 0]
    a_std = float(a.std()) + 1e-8
    costs = r.costs.reshape(-1, r.costs.shape[-1])[flat]
    return SampleBatch(
        obs=obs_kept,
        actions=actions,
        logp=logp,
        advantages=torch.as_tensor((a - a.mean()) / a_std, dtype=torch.float32),
        returns=torch.as_tensor(returns, dtype=torch.float32),
        cost_advantages=torch.as_tensor(adv[:, 1:] - adv[:, 1:].mean(0), dtype=torch.float32),
        mean_costs=torch.as_tensor(costs.mean(0), dtype=torch.float32),
        kept=float(flat.mean()),
        discarded=int((~flat).sum()),
        advantage_std=a_std,
    )
