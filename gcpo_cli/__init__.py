"""gcpo: Guided Constrained Policy Optimization for quadrupedal locomotion (Gangapurwala et al.)."""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

ENV_ID = "gcpo/ANYmalVelocity-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="gcpo_cli.env.factory:make_env",
        vector_entry_point="gcpo_cli.env.factory:make_vector_env",
        disable_env_checker=True,
    )
