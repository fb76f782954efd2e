"""The policy update: PPO's clipped objective with the paper's two constrained variants.

- ``ppo``:   maximise L^{CLIP+VF+S} (costs are measured, not optimised).
- ``acppo``: maximise L^{CCLIP+VF+S}, L^CCLIP = L^CLIP - sum_i zeta_i J_Ci(pi_theta) (paper eq. 3),
  with J_Ci(pi_theta) - J_Ci(pi_k) estimated by the importance-weighted cost advantages,
  pessimistically clipped like the reward surrogate: E[max(r A_Ci, clip(r, 1 +- eps) A_Ci)].
  The reward surrogate uses normalised advantages (A / sigma_A), so the cost term is divided by
  the same sigma_A: the loss is (L^CLIP - sum_i zeta_i J_Ci) / sigma_A, and zeta_i is the reward
  per step that a violating step costs. Unscaled, a zeta of 1 weighed a violation about
  sigma_A (~6 in the learning benchmark's hCPPO phase) times as much as a step of reward, and
  the update bought the violation rate down by standing still (measured, BENCHMARKS.md).
- ``hcppo``: maximise L^{CLIP+VF+S} subject to the trust-region cost constraint of paper eq. 1,
  J_Ci(pi_k) + 1/(1-gamma) E[A_Ci] <= d_i, enforced by a backtracking line search after the
  update (``backtrack``).

Costs are per step, so we write the constraint per step (multiplied through by 1 - gamma):
g_i(theta) = mean_cost_i(pi_k) + E[r_t(theta) A_Ci] <= d_i, with A_Ci centred on the batch (so
g_i(theta_k) is the measured mean cost). d_i is then a per-step limit: with indicator costs, the
allowed violation rate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from gcpo_cli.rl.finite import clip_finite_gradients
from gcpo_cli.rl.policy import ActorCritic
from gcpo_cli.rl.storage import SampleBatch


@dataclass(frozen=True)
class PPOParams:
    """``algo.ppo``, every key required (conf/algo/gcpo.yaml holds the values)."""

    clip: float
    epochs: int
    minibatches: int
    value_coef: float
    entropy_coef: float
    max_grad_norm: float
    target_kl: float
    gamma: float
    lam: float
    lr_schedule: str


def adapt_lr(optimizer: torch.optim.Optimizer, kl: float, p: PPOParams) -> float:
    """After an update: divide the rate by 1.5 when its mean KL passed 2 x target_kl, multiply
    it by 1.5 when it stayed under half the target; bounded to [1e-5, 1e-2]. Once per update,
    not per minibatch (rsl_rl's place): per minibatch, the first minibatches of every update
    (ratio ~1, KL ~0) kept raising the rate while KL early stopping cut the epochs before the
    decreases, and the rate climbed to 7e-3 with KLs of 0.1-0.4 (measured, learning benchmark)."""
    lr = optimizer.param_groups[0]["lr"]
    if p.lr_schedule == "adaptive":
        if kl > 2.0 * p.target_kl:
            lr = max(1e-5, lr / 1.5)
        elif kl < 0.5 * p.target_kl:
            lr = min(1e-2, lr * 1.5)
        for group in optimizer.param_groups:
            group["lr"] = lr
    return lr


def surrogate(ratio: torch.Tensor, adv: torch.Tensor, clip: float) -> torch.Tensor:
    """L^CLIP: E[min(r A, clip(r, 1-eps, 1+eps) A)]."""
    return torch.min(ratio * adv, torch.clamp(ratio, 1 - clip, 1 + clip) * adv).mean()


def cost_surrogate(ratio: torch.Tensor, cost_adv: torch.Tensor, clip: float) -> torch.Tensor:
    """(n_costs,) pessimistic E[max(r A_C, clip(r) A_C)]: the estimated change of each J_Ci."""
    r = ratio[:, None]
    return torch.max(r * cost_adv, torch.clamp(r, 1 - clip, 1 + clip) * cost_adv).mean(0)


def loss_terms(
    policy: ActorCritic, b: SampleBatch, idx: torch.Tensor, p: PPOParams, zeta: torch.Tensor
) -> dict[str, torch.Tensor]:
    """Every term of L^{CCLIP+VF+S} on the minibatch ``idx``; ``loss`` is what is minimised.
    With zeta = 0 it is PPO's L^{CLIP+VF+S}."""
    dist, values = policy.heads(b.obs[idx])
    logp = dist.log_prob(b.actions[idx]).sum(-1)
    ratio = torch.exp(logp - b.logp[idx])
    clip_obj = surrogate(ratio, b.advantages[idx], p.clip)
    cost_change = cost_surrogate(ratio, b.cost_advantages[idx], p.clip)
    penalty = (zeta * (b.mean_costs + cost_change)).sum() / b.advantage_std  # sum zeta_i J_Ci
    value_loss = ((values - b.returns[idx]) ** 2).mean()
    entropy = dist.entropy().sum(-1).mean()
    loss = -(clip_obj - penalty) + p.value_coef * value_loss - p.entropy_coef * entropy
    with torch.no_grad():
        log_ratio = logp - b.logp[idx]
        approx_kl = ((ratio - 1) - log_ratio).mean()  # Schulman's k3 estimator
        clip_frac = ((ratio - 1).abs() > p.clip).float().mean()
    return {
        "loss": loss,
        "surrogate": clip_obj,
        "penalty": penalty,
        "value_loss": value_loss,
        "entropy": entropy,
        "approx_kl": approx_kl,
        "clip_fraction": clip_frac,
    }


def update(
    policy: ActorCritic,
    optimizer: torch.optim.Optimizer,
    b: SampleBatch,
    p: PPOParams,
    zeta: torch.Tensor,
    generator: torch.Generator,
    critic_only: bool = False,
    imitation: Callable[[], torch.Tensor] | None = None,
) -> dict[str, float]:
    """Epochs of minibatch Adam steps with KL early stopping; mean of each term. With
    ``critic_only`` only the value loss is minimised (the actor and log-std stay as they are)
    and the learning rate is not adapted. ``imitation``, when given, is added to every
    minibatch's loss (an imitation term on reference pairs, weighted already)."""
    n = len(b.obs)
    size = max(1, n // p.minibatches)
    sums: dict[str, float] = {}
    count, stopped = 0, False
    for _ in range(p.epochs):
        order = torch.randperm(n, generator=generator)
        for start in range(0, n - size + 1, size):
            terms = loss_terms(policy, b, order[start : start + size], p, zeta)
            if imitation is not None and not critic_only:
                terms["imitation_loss"] = imitation()
                terms["loss"] = terms["loss"] + terms["imitation_loss"]
            optimizer.zero_grad()
            (terms["value_loss"] if critic_only else terms["loss"]).backward()
            clip_finite_gradients(policy, p.max_grad_norm)
            optimizer.step()
            for k, v in terms.items():
                sums[k] = sums.get(k, 0.0) + float(v.detach())
            count += 1
            if float(terms["approx_kl"]) > 1.5 * p.target_kl and not critic_only:
                stopped = True
                break
        if stopped:
            break
    out = {k: v / max(count, 1) for k, v in sums.items()}
    if not critic_only:
        adapt_lr(optimizer, out["approx_kl"], p)
    out["kl_stopped"] = float(stopped)
    out["lr"] = float(optimizer.param_groups[0]["lr"])
    out["minibatch_steps"] = float(count)
    return out


def backtrack(
    old: list[torch.Tensor],
    new: list[torch.Tensor],
    params: list[nn.Parameter],
    constraint: Callable[[], np.ndarray],
    limits: np.ndarray,
    start: np.ndarray,
    shrink: float,
    max_steps: int,
) -> float:
    """hCPPO's enforcement: try theta_k + s (theta_new - theta_k) for s = 1, shrink, shrink^2,
    ...; accept the first s at which every constraint surrogate g_i satisfies
    g_i <= max(d_i, g_i(theta_k)) (within the limit, or, where pi_k already broke it, no worse).
    Returns the accepted s, or 0 after reverting to theta_k when no step is acceptable."""
    bound = np.maximum(limits, start)
    step = 1.0
    for _ in range(max_steps):
        with torch.no_grad():
            for prm, a, b in zip(params, old, new, strict=True):
                prm.copy_(a + step * (b - a))
        if np.all(constraint() <= bound + 1e-12):
            return step
        step *= shrink
    with torch.no_grad():
        for prm, a in zip(params, old, strict=True):
            prm.copy_(a)
    return 0.0


def constraint_surrogate(policy: ActorCritic, b: SampleBatch, which: torch.Tensor) -> np.ndarray:
    """g_i(theta) = mean_cost_i + E[r(theta) A_Ci] on the whole batch, for the costs ``which``."""
    with torch.no_grad():
        logp = policy.distribution(b.obs).log_prob(b.actions).sum(-1)
        ratio = torch.exp(logp - b.logp)
        g = b.mean_costs + (ratio[:, None] * b.cost_advantages).mean(0)
    return g[which].numpy().astype(float)
