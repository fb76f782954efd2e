"""Everything one training run holds, and the two things Alg. 1 does with it.

``policy_optimization(kind)`` is one iteration of PolicyOptimization: a rollout of
``n_steps`` (the paper's l_episode) in every environment, the eta discard, GAE, and an update
with PPO, aCPPO or hCPPO. ``guided(it_max)`` is one GuidedPolicyUpdate. ``state_dict`` holds what
a checkpoint needs: networks, optimisers, normaliser, curriculum, counters, RNG states.

Environments persist across policy iterations: a rollout continues every episode where the last
one stopped, and an episode ends only by a termination or a time-limit truncation (which
bootstraps from the critic). Only the first rollout of a run (or of a resumed run) resets them,
seeded by the run seed and the iteration number: a resumed run starts fresh episodes at its
resume point (the simulators' states are not checkpointed), and an uninterrupted run is
deterministic under its seed. Before, every iteration reset every environment, so no episode
outlived a rollout (0.5 s) and the policy never saw a steady gait.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np
import torch

from gcpo_cli.env.protocol import ACTION_DIM, ETA_NAMES, KAPPA_NAMES, OBS_DIM, obs_names
from gcpo_cli.env.violations import kappa_rates, kappa_violated
from gcpo_cli.errors import require
from gcpo_cli.rl.finite import require_finite
from gcpo_cli.rl.guided import (
    GuidedParams,
    ImitationParams,
    ReferencePool,
    guided_update,
    imitation_loss,
)
from gcpo_cli.rl.policy import ActorCritic
from gcpo_cli.rl.ppo import PPOParams, backtrack, constraint_surrogate, update
from gcpo_cli.rl.storage import Rollout, make_batch
from gcpo_cli.runs import stream_seed


@dataclass(frozen=True)
class ConstraintParams:
    zeta: np.ndarray  # (n_costs,) aCPPO penalty coefficients
    limits: np.ndarray  # (n_costs,) hCPPO per-step limits d_i
    hard: np.ndarray  # (n_costs,) bool: which costs hCPPO constrains (the paper leaves out ZMP)
    indicator: bool  # costs as violation indicators 1[C_i > 0] instead of the raw C_i
    eta_terminal_reward: float
    eta_max_discard: int
    backtrack_shrink: float
    backtrack_steps: int
    # hCPPO where pi_k already breaks a hard limit d_i: that constraint's surrogate is also
    # minimised in the update (weight recovery_zeta), as CPO's recovery step does (Achiam et al.
    # 2017), so that the update's direction lowers it and the line search can accept a step
    # (conf/algo/gcpo.yaml: what was measured without it)
    recovery_zeta: float


@dataclass(frozen=True)
class Curriculum:
    """x_{j+1} = x_j ** exponent per policy iteration (Hwangbo et al.'s k_c schedule), for the
    noise scale s_c and the penalty-coefficient scale k_c."""

    noise_start: float
    noise_exponent: float
    reward_start: float
    reward_exponent: float


@dataclass(frozen=True)
class Exploration:
    """How actions are sampled around the policy's mean during rollouts.

    ``white``: independent N(0, sigma^2) every control step. ``ar1``: the same marginal
    N(0, sigma^2), but correlated in time, e_t = beta e_{t-1} + sqrt(1 - beta^2) xi_t, so that
    at 400 Hz the noise moves the legs instead of being filtered away by the drives (or
    exciting them at 200 Hz); beta = exp(-dt / tau). PPO's ratios use the marginal density in
    both cases (the usual approximation for coloured exploration noise). Every key required
    (conf/algo/gcpo.yaml holds the values)."""

    kind: str
    correlation: float  # beta of ar1
    # hCPPO: every log-std set to log(hard_std) at the phase's first policy iteration (None: as
    # the aCPPO phase left it). Measured (BENCHMARKS.md "Learning"): from trot_omni_quick's
    # clone hCPPO lost a speed in 3 of 13 evaluations at sigma 0.082 and in none at 0.02; from
    # trot_force_torque's, at 0.02 it fell in all 16
    hard_std: float | None

    def __post_init__(self) -> None:
        require(self.kind in ("white", "ar1"), "algo.exploration.kind", self.kind, "white or ar1")
        require(
            self.hard_std is None or self.hard_std > 0,
            "algo.exploration.hard_std",
            self.hard_std,
            "null or a std > 0 (rad)",
        )
        require(
            0 <= self.correlation < 1,
            "algo.exploration.correlation",
            self.correlation,
            "beta in [0, 1)",
        )


@contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """torch's intra-op threads set to ``n`` for a block, then back to what they were."""
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)


class Trainer:
    """Trains on ``env``, any vector env of :mod:`gcpo_cli.env.protocol`: a rollout reads its
    ``info`` costs, eta, reward_terms, base_twist, command and final_obs, and sets the
    curriculum through ``set_curriculum``."""

    def __init__(
        self,
        env,
        policy: ActorCritic,
        n_steps: int,
        ppo: PPOParams,
        lr: float,
        constraints: ConstraintParams,
        curriculum: Curriculum,
        guided: GuidedParams,
        pool: ReferencePool | None,
        seed: int,
        exploration: Exploration,
        critic_warmup: int,
        freeze_norm: bool,
        imitation: ImitationParams,
        update_threads: int = 1,
    ) -> None:
        self.env, self.policy, self.n_steps = env, policy, n_steps
        # the updates run while the environments wait, so they may use the cores the worker
        # processes step on (train.update_threads); collection keeps the stage's own setting,
        # as a second torch thread there competes with the workers for their cores
        self.update_threads = update_threads
        self.ppo, self.c, self.curriculum, self.guided_params = ppo, constraints, curriculum, guided
        self.pool = pool
        self.seed = seed
        self.exploration = exploration
        # the first policy iterations of a run update only the critic (for gcpo: on the imitated
        # policy's own rollouts): a critic that starts from nothing would otherwise pull the
        # imitated policy off its gait
        self.critic_warmup = critic_warmup
        # keep the normaliser the policy was imitated (or loaded) with: renormalising on rollout
        # states (other commands, other noise) would change the policy's function under it
        self.freeze_norm = freeze_norm
        self.imitation = imitation
        self.optimizer = torch.optim.Adam(policy.parameters(), lr=lr)
        self.guided_optimizer = torch.optim.Adam(policy.actor.parameters(), lr=guided.lr)
        self.generator = torch.Generator().manual_seed(seed)
        self.noise_scale, self.reward_scale = curriculum.noise_start, curriculum.reward_start
        self.iteration = 0  # policy iterations done
        self.env_steps = 0
        self.plan_index = 0  # position in the unrolled Alg. 1 (see algorithm.plan)
        self.hard_std_set = False  # exploration.hard_std applied (once, at hCPPO's start)
        self.obs_dim = int(env.single_observation_space.shape[0])  # 109, or a task's own state
        self.obs_names = obs_names() if self.obs_dim == OBS_DIM else ()
        n = env.num_envs
        self.rollout = Rollout(n_steps, n, self.obs_dim, ACTION_DIM, len(KAPPA_NAMES))
        self._obs: np.ndarray | None = None  # the environments' current observations
        self._noise = torch.zeros(n, ACTION_DIM)
        self._length = np.zeros(n)  # steps into each running episode
        self._return = np.zeros(n)  # its discounted return so far ...
        self._discount = np.ones(n)  # ... and gamma^length

    # -- PolicyOptimization -------------------------------------------------------------------
    def _start_episodes(self) -> np.ndarray:
        """Reset every environment: at a run's (or a resumed run's) first rollout only."""
        obs, _ = self.env.reset(seed=stream_seed(self.seed, self.iteration))
        self._length[:], self._return[:], self._discount[:] = 0.0, 0.0, 1.0
        self._noise = self._draw_noise(torch.zeros_like(self._noise), np.ones(len(obs), bool))
        return obs

    def _draw_noise(self, previous: torch.Tensor, fresh: np.ndarray) -> torch.Tensor:
        xi = torch.randn(previous.shape, generator=self.generator)
        if self.exploration.kind == "white":
            return xi
        beta = self.exploration.correlation
        noise = beta * previous + np.sqrt(1 - beta**2) * xi
        start = torch.as_tensor(fresh)
        noise[start] = xi[start]  # a new episode starts from the stationary distribution
        return noise

    def collect(self) -> dict[str, float]:
        """One rollout of n_steps in every environment; returns its episode statistics."""
        env, r = self.env, self.rollout
        env.set_curriculum(self.noise_scale, self.reward_scale)
        obs = self._start_episodes() if self._obs is None else self._obs
        require_finite("the observations", obs, self.obs_names)
        eta_sum, term_names, term_sums = np.zeros(len(ETA_NAMES)), None, None
        twist_err = np.zeros(3)
        ended_lengths, ended_returns = [], []
        gamma = self.ppo.gamma
        std = self.policy.log_std.exp().detach()
        for t in range(self.n_steps):
            with torch.no_grad():
                mean = self.policy.mean(torch.as_tensor(obs))
                action = (mean + std * self._noise).numpy()
            next_obs, reward, terminated, truncated, info = env.step(action)
            require_finite("the observations", next_obs, self.obs_names)  # before it is acted on
            require_finite("the rewards", reward)
            require_finite("the costs", info["costs"], KAPPA_NAMES)  # before 1[C > 0] hides a NaN
            costs = kappa_violated(info["costs"]) if self.c.indicator else info["costs"]
            done = terminated | truncated
            final = next_obs
            if done.any():  # the ended episodes' last observations bootstrap their values
                require_finite("the final observations", info["final_obs"][done], self.obs_names)
                final = np.where(done[:, None], info["final_obs"], next_obs)
            r.add(t, obs, action, reward, costs, terminated, truncated, final)
            terms = info["reward_terms"]
            if term_names is None:
                term_names, term_sums = list(terms), np.zeros(len(terms))
            # each term's mean over the environments, all in one reduction (as np.mean of each:
            # the same sums, a tenth of the calls)
            term_sums += np.array([terms[k] for k in term_names]).mean(axis=1)
            eta_sum += info["eta"][terminated].sum(axis=0)
            twist_err += np.mean((info["base_twist"] - info["command"]) ** 2, axis=0)
            self._return += self._discount * reward
            self._discount *= gamma
            self._length += 1
            ended_lengths += self._length[done].tolist()
            ended_returns += self._return[done].tolist()
            self._length[done], self._return[done], self._discount[done] = 0.0, 0.0, 1.0
            self._noise = self._draw_noise(self._noise, done)
            obs = next_obs
        self._obs = obs
        self.env_steps += self.n_steps * env.num_envs
        stats = {
            f"reward_{k}": float(v) / self.n_steps
            for k, v in zip(term_names, term_sums, strict=True)  # set: n_steps >= 1
        }
        stats.update({f"eta_{k}": float(c) for k, c in zip(ETA_NAMES, eta_sum, strict=True)})
        stats["reward_mean"] = float(r.rewards.mean())
        # the average discounted return of the episodes that ended in this rollout (they may
        # have begun rollouts earlier) and, as far as they got, of those still running
        running = self._return[self._length > 0].tolist()
        stats["discounted_return"] = float(np.mean(ended_returns + running))
        stats["episodes_ended"] = float(len(ended_lengths))
        stats["terminations"] = float(r.terminated.sum())
        stats["episode_length"] = float(np.mean(ended_lengths)) if ended_lengths else np.nan
        stats["running_length"] = float(self._length.mean())  # of the episodes still going
        for k, name in enumerate(("forward", "lateral", "yaw")):
            stats[f"tracking_rms_{name}"] = float(np.sqrt(twist_err[k] / self.n_steps))
        stats.update({f"violation_rate_{k}": v for k, v in kappa_rates(r.costs).items()})
        return stats

    def policy_optimization(self, kind: str, alpha: float = 0.0) -> dict[str, float]:
        """Collect, then update with ``kind`` in {"ppo", "acppo", "hcppo"}; ``alpha`` is Alg. 1's
        guidance weight at this step (it scales the optional imitation term)."""
        if kind == "hcppo" and self.exploration.hard_std is not None and not self.hard_std_set:
            with torch.no_grad():
                self.policy.log_std.fill_(float(np.log(self.exploration.hard_std)))
            self.hard_std_set = True
        tick = time.perf_counter()
        stats = self.collect()
        stats["collect_s"] = time.perf_counter() - tick
        tick = time.perf_counter()
        with torch_threads(self.update_threads):
            stats.update(self._update(kind, alpha))
        stats["update_s"] = time.perf_counter() - tick
        stats["log_std_mean"] = float(self.policy.log_std.detach().mean())
        stats.update(noise_scale=self.noise_scale, reward_scale=self.reward_scale)
        self.iteration += 1
        c = self.curriculum
        self.noise_scale = self.noise_scale**c.noise_exponent
        self.reward_scale = self.reward_scale**c.reward_exponent
        return stats

    def _update(self, kind: str, alpha: float) -> dict[str, float]:
        """Normaliser, batch (eta discard, GAE) and the policy update on the last rollout."""
        stats: dict[str, float] = {}
        if not self.freeze_norm:
            self.policy.norm.update(torch.as_tensor(self.rollout.obs.reshape(-1, self.obs_dim)))
        batch = make_batch(
            self.rollout,
            self.policy,
            self.ppo.gamma,
            self.ppo.lam,
            self.c.eta_max_discard,
            self.c.eta_terminal_reward,
        )
        zeta = torch.as_tensor(self.c.zeta if kind == "acppo" else np.zeros_like(self.c.zeta))
        if kind == "hcppo":  # recovery: the hard constraints pi_k breaks enter the update
            broken = self.c.hard & (batch.mean_costs.numpy() > self.c.limits)
            zeta = torch.as_tensor(self.c.recovery_zeta * broken.astype(float))
        actor = [*self.policy.actor.parameters(), self.policy.log_std]
        old = [p.detach().clone() for p in actor]
        warming = self.iteration < self.critic_warmup
        coef = self.imitation.coef
        if kind == "hcppo" and self.imitation.hard_coef is not None:
            coef = self.imitation.hard_coef
        weight = coef * max(alpha, self.imitation.floor)
        imitate = None
        if weight > 0 and self.pool is not None:
            size = self.imitation.minibatch

            def imitate():
                return weight * imitation_loss(self.policy, self.pool, size)

        terms = update(
            self.policy,
            self.optimizer,
            batch,
            self.ppo,
            zeta.float(),
            self.generator,
            warming,
            imitate,
        )
        stats["imitation_weight"] = weight
        stats["critic_only"] = float(warming)
        if kind == "hcppo" and not warming:
            which = torch.as_tensor(self.c.hard)
            start = batch.mean_costs[which].numpy().astype(float)
            terms["hcppo_step"] = backtrack(
                old,
                [p.detach().clone() for p in actor],
                actor,
                lambda: constraint_surrogate(self.policy, batch, which),
                self.c.limits[self.c.hard],
                start,
                self.c.backtrack_shrink,
                self.c.backtrack_steps,
            )
        for k, name in enumerate(KAPPA_NAMES):
            stats[f"cost_{name}"] = float(batch.mean_costs[k])
            stats[f"limit_{name}"] = float(self.c.limits[k]) if self.c.hard[k] else float("nan")
            stats[f"zeta_{name}"] = float(zeta[k])
        stats.update(terms)
        stats.update(kept_fraction=batch.kept, discarded_steps=float(batch.discarded))
        return stats

    # -- GuidedPolicyUpdate -------------------------------------------------------------------
    def guided(self, it_max: int) -> dict[str, float]:
        if self.pool is None:
            raise RuntimeError("guided update without a reference dataset")
        params = self.guided_params
        if self.hard_std_set and self.exploration.hard_std is not None:
            # hCPPO's guided updates (hard_alpha) must not lift exploration.hard_std back to the
            # aCPPO floor: the phase's sigma is its floor from here on
            floor = min(params.min_log_std, float(np.log(self.exploration.hard_std)))
            params = replace(params, min_log_std=floor)
        with torch_threads(self.update_threads):
            return guided_update(self.policy, self.guided_optimizer, self.pool, it_max, params)

    # -- checkpoints --------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "policy": self.policy.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "guided_optimizer": self.guided_optimizer.state_dict(),
            "generator": self.generator.get_state(),
            "torch_rng": torch.get_rng_state(),
            "curriculum": {"noise_scale": self.noise_scale, "reward_scale": self.reward_scale},
            "counters": {
                "iteration": self.iteration,
                "env_steps": self.env_steps,
                "plan_index": self.plan_index,
                "hard_std_set": self.hard_std_set,
            },
            "reference_left": None if self.pool is None else self.pool.state(),
        }

    def load_state_dict(self, state: dict) -> None:
        """The run as it was after its last finished step; its environments start fresh
        episodes at the next rollout (see the module docstring)."""
        self.policy.load_state_dict(state["policy"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.guided_optimizer.load_state_dict(state["guided_optimizer"])
        self.generator.set_state(state["generator"])
        torch.set_rng_state(state["torch_rng"])
        self.noise_scale = float(state["curriculum"]["noise_scale"])
        self.reward_scale = float(state["curriculum"]["reward_scale"])
        counters = state["counters"]
        self.iteration, self.env_steps = int(counters["iteration"]), int(counters["env_steps"])
        self.plan_index = int(counters["plan_index"])
        self.hard_std_set = bool(counters.get("hard_std_set", False))  # older checkpoints: unset
        if self.pool is not None and state["reference_left"] is not None:
            self.pool.restore(state["reference_left"])
        self._obs = None
