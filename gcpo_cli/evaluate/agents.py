"""What is evaluated: a policy from a training checkpoint, or the model-based trot controller.

Both map the 109-dimensional observation to joint targets for a batch of instances; the trot
keeps a gait clock per instance, so both are told when instances respawn.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.settings import EnvConfig
from gcpo_cli.errors import require


def checkpoint_path(given: str) -> Path:
    """A ``.pt`` file as given (or under the project's root: pretrained/gcpo_policy.pt from any
    directory), or a train run directory's ``checkpoints/last.pt``."""
    from gcpo_cli.hydra_configs import project_path

    path = Path(given)
    if path.is_dir():
        return path / "checkpoints" / "last.pt"
    return project_path(given) or path


def policy_checkpoint(
    cfg: DictConfig, env: EnvConfig, instead: str = "controller=trot for the baseline"
) -> dict:
    """The checkpoint of ``cfg.checkpoint``, checked against the robot and layout of ``env``;
    ``instead`` says what the stage runs without one."""
    from gcpo_cli.rl.checkpoint import check_checkpoint, load_checkpoint

    require(
        cfg.checkpoint is not None,
        "checkpoint",
        None,
        f"a train run directory or .pt file (or {instead})",
    )
    path = checkpoint_path(str(cfg.checkpoint))
    payload = load_checkpoint(path)
    check_checkpoint(payload, path, env)
    return payload


def trained_network(cfg: DictConfig, say: bool = False) -> DictConfig:
    """``cfg`` with ``actuator.path`` set to the network the checkpoint was trained on, when no
    network is at the configured path and the checkpoint's own is found (as given, or under the
    project's root: the shipped pretrained/anydrive.pt). So ``gcpo evaluate
    checkpoint=pretrained/gcpo_policy.pt`` runs right after install; a given network always wins."""
    from gcpo_cli.hydra_configs import project_path
    from gcpo_cli.rl.checkpoint import load_checkpoint

    act = cfg.actuator
    if act.type != "net" or Path(str(act.path)).is_file() or cfg.checkpoint is None:
        return cfg
    path = checkpoint_path(str(cfg.checkpoint))
    if not path.is_file():
        return cfg
    trained = load_checkpoint(path).get("config", {}).get("actuator", {})
    found = project_path(str(trained.get("path"))) if trained.get("type") == "net" else None
    if found is None:
        return cfg
    cfg = cfg.copy()
    cfg.actuator.path = str(found)
    if say:
        print(
            f"gcpo: actuator.path: no network at '{act.path}'; using the one {path} was "
            f"trained on, '{found}'",
            file=sys.stderr,
        )
    return cfg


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
