"""GuidedPolicyUpdate of Alg. 1: supervised steps towards the reference controller's actions.

Two readings, chosen by ``algo.guided.mode``:

``literal`` — Alg. 1 as written: l_batch = it_max / n_batch state-action pairs (s, a*) are drawn
from the reference set D; n_batch times, the policy's mean action on all of them is regressed
onto a* (one Adam step on the sum of squared errors, averaged over the pairs); then the used
pairs are removed from D, and once D is used up guided updates do nothing. Measured here, this
barely imitates: a whole default run made 400 Adam steps, each pair was used in 10 of them.

``fit`` (default) — the same objective fitted to convergence: it_max = alpha s_max counts pair
visits, spent as minibatch Adam steps (``minibatch`` pairs each) over shuffled passes through
D's training part; D is never emptied, so every outer iteration of Alg. 1 pulls the policy back
to the teacher with the weight alpha. Whole episodes (``val_fraction`` of them) are held out
and their MSE is logged after every update (``guided_mse_val``): imitation is judged on states
the fit did not see.

Starts are weighted (``start_weight``): when a standing robot is told to move, the teacher's
first few actions decide whether it walks off, and they are a fraction of a percent of D. Fitted
uniformly, a clone's error on them was 4.5 times its average and it stood on under a 0.25 m/s
command; with those pairs (the first ``start_window_s``) drawn 20 times as often it walked off
(measured on one fit). Touchdowns can be weighted the same way (``touchdown_weight``: the pairs
of the first ``touchdown_window_s`` after a foot lands, where the shipped clone broke the κ
joint-acceleration limit 4-5.5 times as often as its teacher at 0.5-0.8 m/s; 1: off); a pair in
both windows gets the larger weight. With weights, minibatches are drawn with replacement in
proportion.

Either way the policy's log-std is lowered by ``entropy_decrease`` afterwards (not below
``min_log_std``): the paper found that without it "the policy search still preferred
exploration"; and the observation normaliser first takes in the reference states, which are
states of the same MDP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from gcpo_cli.errors import require
from gcpo_cli.rl.policy import ActorCritic

MODES = ("literal", "fit")


@dataclass(frozen=True)
class GuidedParams:
    """``algo.guided``, every key required (conf/algo/gcpo.yaml holds the values; the modes and
    the start weighting: module docstring)."""

    n_batch: int
    lr: float
    entropy_decrease: float
    min_log_std: float
    mode: str
    minibatch: int
    val_fraction: float
    start_weight: float
    start_window_s: float
    touchdown_weight: float
    touchdown_window_s: float
    obs_noise: float

    def __post_init__(self) -> None:
        require(self.obs_noise >= 0, "algo.guided.obs_noise", self.obs_noise, ">= 0 (0: off)")
        require(self.mode in MODES, "algo.guided.mode", self.mode, f"one of {list(MODES)}")
        require(self.minibatch >= 1, "algo.guided.minibatch", self.minibatch, "an integer >= 1")
        require(
            0 <= self.val_fraction < 1,
            "algo.guided.val_fraction",
            self.val_fraction,
            "a fraction in [0, 1)",
        )
        require(self.start_weight >= 1, "algo.guided.start_weight", self.start_weight, ">= 1")
        require(self.start_window_s >= 0, "algo.guided.start_window_s", self.start_window_s, ">= 0")
        require(
            self.touchdown_weight >= 1,
            "algo.guided.touchdown_weight",
            self.touchdown_weight,
            ">= 1 (1: off)",
        )
        require(
            self.touchdown_window_s >= 0,
            "algo.guided.touchdown_window_s",
            self.touchdown_window_s,
            ">= 0",
        )


def pair_weights(
    since_start: np.ndarray, since_touchdown: np.ndarray, p: GuidedParams, dt: float
) -> np.ndarray:
    """(T,) how often each pair of D is drawn, relative to the rest: ``start_weight`` in the
    first ``start_window_s`` after a move from standing, ``touchdown_weight`` in the first
    ``touchdown_window_s`` after a foot lands, the larger of the two where both hold, else 1."""
    weights = np.where(since_start < p.start_window_s / dt, p.start_weight, 1.0)
    landing = since_touchdown < p.touchdown_window_s / dt
    return np.where(landing, np.maximum(weights, p.touchdown_weight), weights)


class ReferencePool:
    """The reference set D: (s, a*) pairs, drawn without replacement (``literal``), or visited in
    shuffled passes over its training part with held-out episodes (``fit``)."""

    def __init__(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        rng: np.random.Generator,
        episodes: np.ndarray | None = None,
        val_fraction: float = 0.0,
        weights: np.ndarray | None = None,
        obs_noise: np.ndarray | None = None,
    ) -> None:
        # copies, row-major whatever the caller's layout: every use gathers rows
        self.obs = np.array(obs, dtype=np.float32, order="C")
        self.actions = np.array(actions, dtype=np.float32, order="C")
        self.rng = rng
        # (obs_dim,) std of the noise added to every minibatch's states (``algo.guided.obs_noise``)
        self.obs_noise = None if obs_noise is None else np.asarray(obs_noise, dtype=np.float32)
        val = np.zeros(len(obs), dtype=bool)
        if episodes is not None and val_fraction > 0:
            keys = np.unique(episodes)
            held = rng.choice(keys, max(1, int(round(val_fraction * len(keys)))), replace=False)
            val = np.isin(episodes, held) if len(keys) > 1 else val
        self.train_idx, self.val_idx = np.flatnonzero(~val), np.flatnonzero(val)
        self.remaining = rng.permutation(self.train_idx)  # literal: what is left of D
        self.order = rng.permutation(self.train_idx)  # fit: the current pass
        self.cursor = 0
        # fit with weights: drawn in proportion, with replacement, by inverting their cumulative
        # distribution, built once here. ``rng.choice(..., p=...)`` rebuilds it (and checks p)
        # on every call: 9.5 ms of a 30-40 ms guided step over the 912 k pairs of a walk run,
        # whatever the minibatch size. The same arithmetic and the same uniform draws as
        # choice, so the same pairs (tests/test_rl.py)
        self.cdf = None
        if weights is not None and not np.all(weights[self.train_idx] == 1):
            w = weights[self.train_idx].astype(float)
            self.cdf = (w / w.sum()).cumsum()
            self.cdf /= self.cdf[-1]

    def __len__(self) -> int:
        return len(self.remaining)

    def take(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Up to ``count`` pairs, removed from the pool (literal)."""
        used, self.remaining = self.remaining[:count], self.remaining[count:]
        return self.obs[used], self.actions[used]

    def minibatch(self, size: int) -> tuple[np.ndarray, np.ndarray]:
        """The next ``size`` pairs of the current shuffled pass (fit); a new pass when done. With
        weights, ``size`` pairs drawn in proportion to them instead. With ``obs_noise``, the
        states come with fresh Gaussian noise of that std (the labels stay clean)."""
        if self.cdf is not None:
            used = self.train_idx[self.cdf.searchsorted(self.rng.random(size), side="right")]
        else:
            if self.cursor + size > len(self.order):
                self.order, self.cursor = self.rng.permutation(self.train_idx), 0
            used = self.order[self.cursor : self.cursor + size]
            self.cursor += len(used)
        obs = self.obs[used]
        if self.obs_noise is not None:
            noise = self.rng.standard_normal(obs.shape, dtype=np.float32)
            obs = obs + noise * self.obs_noise
        return obs, self.actions[used]

    def held_out(self) -> tuple[np.ndarray, np.ndarray]:
        return self.obs[self.val_idx], self.actions[self.val_idx]

    def state(self) -> dict:
        return {
            "remaining": torch.as_tensor(self.remaining),
            "order": torch.as_tensor(self.order),
            "cursor": self.cursor,
            "rng": self.rng.bit_generator.state,
        }

    def restore(self, state: dict) -> None:
        self.remaining = state["remaining"].numpy().copy()
        self.order = state["order"].numpy().copy()
        self.cursor = int(state["cursor"])
        self.rng.bit_generator.state = state["rng"]


@dataclass(frozen=True)
class ImitationParams:
    """An imitation term in the RL updates (not in the paper, ``algo.imitation``): every PPO
    minibatch also minimises ``coef`` max(alpha, ``floor``) times the teacher's actions'
    negative log-likelihood under the policy on ``minibatch`` reference pairs, without the
    log-std term (sum_j (mu_j(s) - a*_j)^2 / (2 sigma_j^2), sigma held fixed). Divided by the
    policy's variance, it weighs as much as the PPO surrogate however small sigma is. Alg. 1's
    guided updates pull the policy back to the teacher once per outer iteration; this holds it
    there within every update, decaying with alpha as they do. Every key required
    (conf/algo/gcpo.yaml holds the values)."""

    coef: float
    minibatch: int
    floor: float
    # coef in the hCPPO phase (None: coef). The term is divided by sigma^2, so with
    # exploration.hard_std it pulls the mean (hard_std / sigma)^2 times as hard unless scaled
    hard_coef: float | None

    def __post_init__(self) -> None:
        require(self.coef >= 0, "algo.imitation.coef", self.coef, ">= 0 (0: off)")
        require(
            self.hard_coef is None or self.hard_coef >= 0,
            "algo.imitation.hard_coef",
            self.hard_coef,
            "null or >= 0",
        )
        require(self.minibatch >= 1, "algo.imitation.minibatch", self.minibatch, ">= 1")
        require(0 <= self.floor <= 1, "algo.imitation.floor", self.floor, "in [0, 1]")


def imitation_loss(policy: ActorCritic, pool: ReferencePool, size: int) -> torch.Tensor:
    """sum_j (mu_j(s) - a*_j)^2 / (2 sigma_j^2), averaged over ``size`` reference pairs."""
    obs, target = (torch.as_tensor(a) for a in pool.minibatch(size))
    var = policy.log_std.detach().exp() ** 2
    return (((policy.mean(obs) - target) ** 2) / (2 * var)).sum(-1).mean()


def _mse(policy: ActorCritic, obs: torch.Tensor, target: torch.Tensor) -> float:
    if len(obs) == 0:
        return float("nan")
    with torch.no_grad():
        return float(((policy.mean(obs) - target) ** 2).sum(-1).mean())


def _step(policy: ActorCritic, optimizer, obs: torch.Tensor, target: torch.Tensor) -> float:
    loss = ((policy.mean(obs) - target) ** 2).sum(-1).mean()
    optimizer.zero_grad()
    loss.backward()
    optimizer.step()
    return float(loss.detach())


def guided_update(
    policy: ActorCritic,
    optimizer: torch.optim.Optimizer,
    pool: ReferencePool,
    it_max: int,
    p: GuidedParams,
) -> dict[str, float]:
    """One GuidedPolicyUpdate(theta, D, it_max, n_batch); returns the MSEs before and after."""
    if p.mode == "literal":
        stats = _literal(policy, optimizer, pool, it_max, p)
    else:
        stats = _fit(policy, optimizer, pool, it_max, p)
    if stats["guided_pairs"] > 0:
        with torch.no_grad():
            policy.log_std.sub_(p.entropy_decrease).clamp_(min=p.min_log_std)
    return stats


def _literal(policy, optimizer, pool, it_max, p) -> dict[str, float]:
    obs_np, act_np = pool.take(int(it_max) // p.n_batch)
    if len(obs_np) == 0:
        return {"guided_pairs": 0.0, "guided_mse_before": np.nan, "guided_mse_after": np.nan}
    obs, target = torch.as_tensor(obs_np), torch.as_tensor(act_np)
    policy.norm.update(obs)
    before = _mse(policy, obs, target)
    for _ in range(p.n_batch):
        _step(policy, optimizer, obs, target)
    return {
        "guided_pairs": float(len(obs)),
        "guided_steps": float(p.n_batch),
        "guided_mse_before": before,
        "guided_mse_after": _mse(policy, obs, target),
        "reference_left": float(len(pool)),
    }


def _fit(policy, optimizer, pool, it_max, p) -> dict[str, float]:
    steps = int(np.ceil(int(it_max) / p.minibatch))
    if steps == 0 or len(pool.train_idx) == 0:
        return {"guided_pairs": 0.0, "guided_mse_before": np.nan, "guided_mse_after": np.nan}
    if pool.cursor == 0 and policy.norm.count < 1:  # the first update: D's states, once
        policy.norm.update(torch.as_tensor(pool.obs[pool.train_idx]))
    val_obs, val_act = (torch.as_tensor(a) for a in pool.held_out())
    before = _mse(policy, val_obs, val_act)
    losses = []
    for _ in range(steps):
        obs, target = (torch.as_tensor(a) for a in pool.minibatch(p.minibatch))
        losses.append(_step(policy, optimizer, obs, target))
    tail = losses[-max(1, len(losses) // 10) :]
    after = _mse(policy, val_obs, val_act)
    return {
        "guided_pairs": float(steps * p.minibatch),
        "guided_steps": float(steps),
        "guided_mse_before": before,
        "guided_mse_after": after,
        "guided_mse_train": float(np.mean(tail)),  # the last tenth of the update's minibatches
        "guided_mse_val": after,
        "guided_val_pairs": float(len(val_obs)),
    }
