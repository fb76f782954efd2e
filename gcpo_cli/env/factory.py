"""Entry points for ``gymnasium.make`` / ``gymnasium.make_vec`` and for the stages."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from omegaconf import DictConfig, OmegaConf

from gcpo_cli.env.settings import EnvConfig
from gcpo_cli.errors import require


def env_config(cfg: Mapping | EnvConfig | None = None, overrides: Sequence[str] = ()) -> EnvConfig:
    """An :class:`EnvConfig` from a composed config, a plain dict, or the defaults + overrides."""
    if isinstance(cfg, EnvConfig):
        return cfg
    if cfg is None:
        from gcpo_cli.hydra_configs import compose

        cfg = compose("env_info", overrides)
    if isinstance(cfg, DictConfig):
        cfg = OmegaConf.to_container(cfg, resolve=True)
    return EnvConfig.from_config(cfg)


def make_env(cfg: Mapping | EnvConfig | None = None, overrides: Sequence[str] = (), **kwargs):
    """One environment (``gymnasium.make``)."""
    from gcpo_cli.env.single import ANYmalVelocityEnv

    return ANYmalVelocityEnv(env_config(cfg, overrides), **kwargs)


def make_vector_env(
    num_envs: int = 1,
    cfg: Mapping | EnvConfig | None = None,
    overrides: Sequence[str] = (),
    workers: int = 1,
):
    """``num_envs`` environments, batched in this process or spread over ``workers`` processes.

    A stage passes the :class:`EnvConfig` it parsed; a mapping is parsed here, once, and the
    workers get the parsed object (pickled), not the config to parse again."""
    require(isinstance(num_envs, int) and num_envs >= 1, "num_envs", num_envs, "an integer >= 1")
    require(
        isinstance(workers, int) and 1 <= workers <= num_envs,
        "workers",
        workers,
        f"an integer in [1, num_envs={num_envs}]",
    )
    env_cfg = env_config(cfg, overrides)  # checked here, before any worker starts
    if workers == 1:
        from gcpo_cli.env.batched import BatchedANYmalEnv

        return BatchedANYmalEnv(env_cfg, num_envs)
    from gcpo_cli.env.workers import ProcessVectorEnv

    return ProcessVectorEnv(env_cfg, num_envs, workers)
