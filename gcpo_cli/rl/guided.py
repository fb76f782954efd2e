"""GuidedPolicyUpdate of Alg. 1: supervised steps towards the reference controller's actions.

As Alg. 1 writes it: l_batch = it_max / n_batch state-action pairs (s, a*) are drawn from the
reference set D; n_batch times, the policy's mean action on all of them is regressed onto a*
(one Adam step on the sum of squared errors, averaged over the pairs); then the used pairs are
removed from D. Once D is used up, guided updates do nothing. Afterwards the policy's log-std
is lowered by ``entropy_decrease`` (not below ``min_log_std``): the paper found that without it
"the policy search still preferred exploration". The observation normaliser first takes in the
reference states, which are states of the same MDP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from gcpo_cli.rl.policy import ActorCritic


@dataclass(frozen=True)
class GuidedParams:
    n_batch: int = 10  # rounds of supervised steps per guided update
    lr: float = 1e-3
    entropy_decrease: float = 0.05  # subtracted from every log-std after each guided update
    min_log_std: float = -2.5


class ReferencePool:
    """The reference set D: (s, a*) pairs, drawn without replacement."""

    def __init__(self, obs: np.ndarray, actions: np.ndarray, rng: np.random.Generator) -> None:
        self.obs, self.actions = obs.astype(np.float32), actions.astype(np.float32)
        self.remaining = rng.permutation(len(obs))

    def __len__(self) -> int:
        return len(self.remaining)

    def take(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Up to ``count`` pairs, removed from the pool."""
        used, self.remaining = self.remaining[:count], self.remaining[count:]
        return self.obs[used], self.actions[used]

    def state(self) -> torch.Tensor:
        return torch.as_tensor(self.remaining)

    def restore(self, remaining: torch.Tensor) -> None:
        self.remaining = remaining.numpy().copy()


def guided_update(
    policy: ActorCritic,
    optimizer: torch.optim.Optimizer,
    pool: ReferencePool,
    it_max: int,
    p: GuidedParams,
) -> dict[str, float]:
    """One GuidedPolicyUpdate(theta, D, it_max, n_batch); returns the MSE before and after."""
    obs_np, act_np = pool.take(int(it_max) // p.n_batch)
    if len(obs_np) == 0:
        return {"guided_pairs": 0.0, "guided_mse_before": np.nan, "guided_mse_after": np.nan}
    obs, target = torch.as_tensor(obs_np), torch.as_tensor(act_np)
    policy.norm.update(obs)

    def mse() -> float:
        with torch.no_grad():
            return float(((policy.mean(obs) - target) ** 2).sum(-1).mean())

    before = mse()
    for _ in range(p.n_batch):
        loss = ((policy.mean(obs) - target) ** 2).sum(-1).mean()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    with torch.no_grad():
        policy.log_std.sub_(p.entropy_decrease).clamp_(min=p.min_log_std)
    return {
        "guided_pairs": float(len(obs)),
        "guided_mse_before": before,
        "guided_mse_after": mse(),
        "reference_left": float(len(pool)),
    }
