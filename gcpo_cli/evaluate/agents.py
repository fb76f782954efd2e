"""What is evaluated: a policy from a training checkpoint, or the model-based trot controller.

Both map the 109-dimensional observation to joint targets for a batch of instances; the trot
keeps a gait clock per instance, so both are told when instances respawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gcpo_cli.control.trot import TrotController, TrotParams
from gcpo_cli.env.config import EnvConfig
from gcpo_cli.env.layout import OBS_DIM, obs_names
from gcpo_cli.errors import GcpoError
from gcpo_cli.robot import RobotDescription


def checkpoint_path(given: str) -> Path:
    """A ``.pt`` file as given, or a train run directory's ``checkpoints/last.pt``."""
    path = Path(given)
    if path.is_dir():
        path = path / "checkpoints" / "last.pt"
    return path


def check_checkpoint(payload: dict, path: Path, env_cfg: EnvConfig) -> None:
    """The policy must read this observation layout and have been trained on this robot."""
    norm = payload["trainer"]["policy"].get("norm.mean")
    layout = payload.get("info", {}).get("obs_layout")
    if (norm is not None and norm.numel() != OBS_DIM) or (
        layout is not None and list(layout) != obs_names()
    ):
        width = norm.numel() if norm is not None else len(layout)
        raise GcpoError(
            f"checkpoint: '{path}' was trained for a different observation layout "
            f"({width} inputs, this toolkit's is {OBS_DIM}: gcpo env-info lists it)"
        )
    robot_cfg = payload.get("config", {}).get("robot")
    if robot_cfg is None:
        raise GcpoError(f"checkpoint: '{path}' holds no robot description (config.robot)")
    trained = RobotDescription.from_config(robot_cfg).digest()
    if trained != env_cfg.robot.digest():
        raise GcpoError(
            f"checkpoint: '{path}' was trained for a different robot (description {trained}, "
            f"this evaluation's robot is {env_cfg.robot.digest()}; check the robot.* overrides)"
        )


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
        self.trot = TrotController(env_cfg.robot, num_envs, dt, env_cfg.kp, params)

    def reset(self, env_ids: np.ndarray) -> None:
        self.trot.reset(env_ids)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.trot.act(obs)
