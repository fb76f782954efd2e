"""A :class:`~gcpo_cli.rl.trainer.Trainer` from a composed config (``algo``, ``policy``,
``train.reference``), for every stage that trains (train, compare-sims) and the tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from gcpo_cli.env.protocol import KAPPA_NAMES
from gcpo_cli.errors import require
from gcpo_cli.hydra_configs import from_group
from gcpo_cli.reference.dataset import load_dataset
from gcpo_cli.rl.algorithm import AlgParams
from gcpo_cli.rl.checkpoint import build_policy, check_checkpoint, load_checkpoint
from gcpo_cli.rl.guided import GuidedParams, ImitationParams, ReferencePool, pair_weights
from gcpo_cli.rl.ppo import PPOParams
from gcpo_cli.rl.trainer import ConstraintParams, Curriculum, Exploration, Trainer


def validate_algo(cfg: DictConfig) -> None:
    """Every ``algo`` key, before anything runs."""
    a = cfg.algo
    require(a.name in ("ppo", "cppo", "gcpo"), "algo.name", a.name, "one of ppo, cppo, gcpo")
    s = AlgParams(name=a.name, **a.schedule)
    require(s.outer_iterations >= 0, "algo.schedule.outer_iterations", s.outer_iterations, ">= 0")
    require(s.hard_iterations >= 0, "algo.schedule.hard_iterations", s.hard_iterations, ">= 0")
    require(s.lambda_d <= 0, "algo.schedule.lambda_d", s.lambda_d, "<= 0 (alpha decays)")
    require(0 <= s.hard_alpha <= 1, "algo.schedule.hard_alpha", s.hard_alpha, "in [0, 1] (0: off)")
    for key in ("zeta", "limits"):
        names = sorted(a.constraints[key])
        require(names == sorted(KAPPA_NAMES), f"algo.constraints.{key}", names, f"{KAPPA_NAMES}")
    bad = [h for h in a.constraints.hard if h not in KAPPA_NAMES]
    require(not bad, "algo.constraints.hard", bad, f"names from {KAPPA_NAMES}")
    require(
        isinstance(a.critic_warmup, int) and a.critic_warmup >= 0,
        "algo.critic_warmup",
        a.critic_warmup,
        "an integer >= 0 (policy iterations)",
    )
    from_group(PPOParams, a.ppo, "algo.ppo")
    guided = from_group(GuidedParams, a.guided, "algo.guided")
    noisy = cfg.randomization.get("observation_noise", {}).get("enabled", False)
    require(
        guided.obs_noise == 0 or noisy,
        "algo.guided.obs_noise",
        guided.obs_noise,
        "0 when the randomisation's observation noise is off (it scales that noise)",
    )
    from_group(Exploration, a.exploration, "algo.exploration")
    from_group(ImitationParams, a.imitation, "algo.imitation")
    init = cfg.train.get("init_from")
    require(
        init is None or Path(str(init)).is_file(),
        "train.init_from",
        init,
        "a checkpoint file (.pt) whose policy starts the run",
    )


def policy_arch(cfg: DictConfig, env) -> dict:
    """The ``policy`` config plus the size of the state it reads, as checkpoints store it."""
    obs_dim = int(env.single_observation_space.shape[0])
    return {**OmegaConf.to_container(cfg.policy, resolve=True), "obs_dim": obs_dim}


def constraint_params(c: DictConfig) -> ConstraintParams:
    return ConstraintParams(
        zeta=np.array([c.zeta[k] for k in KAPPA_NAMES], dtype=float),
        limits=np.array([c.limits[k] for k in KAPPA_NAMES], dtype=float),
        hard=np.array([k in c.hard for k in KAPPA_NAMES]),
        indicator=bool(c.indicator),
        eta_terminal_reward=float(c.eta.terminal_reward),
        eta_max_discard=int(c.eta.max_discard),
        backtrack_shrink=float(c.backtrack.shrink),
        backtrack_steps=int(c.backtrack.steps),
        recovery_zeta=float(c.recovery_zeta),
    )


def initial_policy(cfg: DictConfig, env, env_cfg):
    """A fresh policy, or with ``train.init_from`` the policy of that checkpoint (weights,
    normaliser and log-std; its optimiser state and counters are not taken): fine-tuning a
    trained or shipped policy. Its architecture must be the run's."""
    arch = policy_arch(cfg, env)
    policy = build_policy(arch, env_cfg.robot.nominal_q)
    init = cfg.train.get("init_from")
    if init is not None:
        payload = load_checkpoint(init)
        check_checkpoint(payload, Path(str(init)), env_cfg)
        saved = {k: v for k, v in payload["arch"].items() if k != "obs_dim"}
        mine = {k: v for k, v in arch.items() if k != "obs_dim"}
        require(saved == mine, "train.init_from", str(init), f"a policy of the run's shape {mine}")
        policy.load_state_dict(payload["trainer"]["policy"])
    return policy


def make_trainer(cfg: DictConfig, env, env_cfg, n_steps: int, update_threads: int = 1) -> Trainer:
    """The Trainer for ``cfg.algo`` and ``cfg.policy`` on ``env``; its updates run on
    ``update_threads`` torch threads."""
    a = cfg.algo
    guided = from_group(GuidedParams, a.guided, "algo.guided")
    policy = initial_policy(cfg, env, env_cfg)
    pool = None
    if a.name == "gcpo":
        obs, actions, meta = load_dataset(cfg.train.reference, env_cfg.robot.digest())
        noise = None  # the training's observation noise, scaled, on D's states
        if guided.obs_noise > 0:
            noise = guided.obs_noise * env_cfg.randomization.obs_std
        pool = ReferencePool(
            obs,
            actions,
            np.random.default_rng(cfg.seed),
            meta["episode_keys"],
            guided.val_fraction if guided.mode == "fit" else 0.0,
            pair_weights(meta["since_start"], meta["since_touchdown"], guided, env_cfg.control_dt)
            if guided.mode == "fit"
            else None,
            noise,
        )
    k = a.curriculum
    return Trainer(
        env,
        policy,
        n_steps,
        from_group(PPOParams, a.ppo, "algo.ppo"),
        float(a.lr),
        constraint_params(a.constraints),
        Curriculum(k.noise.start, k.noise.exponent, k.reward.start, k.reward.exponent),
        guided,
        pool,
        int(cfg.seed),
        from_group(Exploration, a.exploration, "algo.exploration"),
        int(a.critic_warmup),
        bool(a.freeze_norm) or cfg.train.get("init_from") is not None,
        from_group(ImitationParams, a.imitation, "algo.imitation"),
        update_threads,
    )
