"""What is evaluated: a policy from a training checkpoint, or the model-based trot controller.

Both map the 109-dimensional observation to joint targets for a batch of instances; the trot
keeps a gait clock per instance, so both are told when instances respawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.settings import EnvConfig


def checkpoint_path(given: str) -> Path:
    """A ``.pt`` file as given (or under the project's root: pretrained/gcpo_policy.pt from any
    directory), or a train run directory's ``checkpoints/last.pt``."""
    from gcpo_cli.hydra_configs import project_path

    path = Path(given)
    if path.is_dir():
        return path / "checkpoints" / "last.pt"
    return project_path(given) or path


class PolicyAgent:
    """The deterministic policy (the mean action), as deployed and exported."""

    name = "policy"

    def __init__(self, payload: dict) -> None:
        from gcpo_cli.rl.checkpoint import policy_from_checkpoint

        self.policy = policy_from_checkpoint(payload)

    def reset(self, env_ids: np.ndarray) -> None:
        """Stateless."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        import torch

        with torch.no_grad():
            return self.policy.mean(torch.as_tensor(obs, dtype=torch.float32)).numpy()


class TrotAgent:
    """The gen-reference trot controller, queried every ``dt`` seconds."""

    name = "trot"

    def __init__(self, env_cfg: EnvConfig, num_envs: int, dt: float, params: TrotParams) -> None:
        self.trot = TrotController.for_env(env_cfg, num_envs, params, dt)

    def reset(self, env_ids: np.ndarray) -> None:
        self.trot.reset(env_ids)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.trot.act(obs)
