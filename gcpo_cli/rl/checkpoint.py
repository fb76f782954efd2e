"""Checkpoints (atomic, ``torch.load(weights_only=True)``) and policy export for deployment.

A checkpoint holds the trainer's state (networks, optimisers, normaliser, curriculum, counters,
RNG states), the policy's architecture and the resolved config of the run. Export writes the
deterministic policy, normaliser included, as TorchScript and ONNX: obs (B, 109) -> joint
targets (B, 12).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import torch

from gcpo_cli.env.protocol import ACTION_DIM, KAPPA_NAMES, OBS_DIM, obs_names
from gcpo_cli.env.settings import EnvConfig
from gcpo_cli.errors import GcpoError
from gcpo_cli.rl.policy import ActorCritic
from gcpo_cli.robot import RobotDescription
from gcpo_cli.runs import atomic_write

FORMAT = "gcpo-checkpoint/1"


def build_policy(arch: dict, action_offset: np.ndarray) -> ActorCritic:
    """The actor-critic of ``arch``; ``arch["obs_dim"]`` when it reads another state than the
    109-dimensional observation (the simulator comparison's 34)."""
    return ActorCritic(
        int(arch.get("obs_dim", OBS_DIM)),
        ACTION_DIM,
        len(KAPPA_NAMES),
        torch.as_tensor(action_offset, dtype=torch.float32),
        list(arch["actor_hidden"]),
        list(arch["critic_hidden"]),
        float(arch["init_std"]),
    )


def save_checkpoint(path: Path, state: dict, arch: dict, config: dict, info: dict) -> None:
    payload = {"format": FORMAT, "trainer": state, "arch": arch, "config": config, "info": info}
    atomic_write(path, lambda p: torch.save(payload, p))


def load_checkpoint(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise GcpoError(f"checkpoint: no checkpoint at '{path}' (a run's checkpoints/last.pt)")
    try:
        with warnings.catch_warnings():  # torch warns about foreign pickle protocols first
            warnings.simplefilter("ignore")
            payload = torch.load(path, weights_only=True, map_location="cpu")
    except Exception as exc:  # a truncated or foreign file, or a pickle that would run code
        text = str(exc).strip()
        lines = [ln.strip() for ln in text.splitlines()]
        found = [ln for ln in lines if "GLOBAL" in ln and ("nsupported" in ln or "blocked" in ln)]
        if found:  # a pickle naming code to call (os.system, ...): refused, never run
            raise GcpoError(
                f"checkpoint: '{path}' was refused by torch.load(weights_only=True): it names "
                f"Python code to run when loaded ({found[0]}); not loaded"
            ) from None
        detail = [ln for ln in lines if ln.startswith("Unsupported")] or lines[:1]  # torch 2.x
        raise GcpoError(
            f"checkpoint: '{path}' is not a readable torch checkpoint "
            f"(torch.load(weights_only=True): {detail[0] if detail else type(exc).__name__})"
        ) from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise GcpoError(f"checkpoint: '{path}' is not a gcpo training checkpoint ({FORMAT})")
    return payload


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


def policy_from_checkpoint(payload: dict) -> ActorCritic:
    state = payload["trainer"]["policy"]
    policy = build_policy(payload["arch"], state["action_offset"].numpy())
    policy.load_state_dict(state)
    return policy.eval()


class _Deployed(torch.nn.Module):
    """Just the deterministic action: normaliser, actor, nominal offset."""

    def __init__(self, policy: ActorCritic) -> None:
        super().__init__()
        self.norm, self.actor = policy.norm, policy.actor
        self.register_buffer("action_offset", policy.action_offset.clone())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.action_offset + self.actor(self.norm(obs))


def export(checkpoint: str | Path, out_dir: str | Path) -> tuple[Path, Path]:
    """policy.torchscript.pt and policy.onnx in ``out_dir``; both written atomically."""
    policy = policy_from_checkpoint(load_checkpoint(checkpoint))
    module = _Deployed(policy).eval()
    out_dir = Path(out_dir)
    example = torch.zeros(1, policy.norm.mean.shape[0])
    with warnings.catch_warnings():  # both exporters warn about their own deprecation paths
        warnings.simplefilter("ignore")
        scripted = torch.jit.trace(module, example)
        ts = out_dir / "policy.torchscript.pt"
        atomic_write(ts, lambda p: scripted.save(str(p)))
        onnx = out_dir / "policy.onnx"
        atomic_write(
            onnx,
            lambda p: torch.onnx.export(
                module,
                (example,),
                str(p),
                input_names=["obs"],
                output_names=["joint_targets"],
                dynamic_axes={"obs": {0: "batch"}, "joint_targets": {0: "batch"}},
                dynamo=False,
            ),
        )
    return ts, onnx
