"""The paper's 109-dimensional observation, block by block, and its action layout."""

from __future__ import annotations

from gcpo_cli.robot import JOINT_NAMES

# {b_h, O, v_base, w_base, J_t, J^des_{t-1..t-4}, dJ_{t,t-1,t-2}, V_base}, in the paper's order.
OBS_BLOCKS: tuple[tuple[str, int], ...] = (
    ("base_height", 1),
    ("orientation", 3),  # roll, pitch, yaw (ZYX Euler angles)
    ("linear_velocity", 3),  # base frame
    ("angular_velocity", 3),  # base frame
    ("joint_position", 12),
    ("previous_actions", 48),  # policy outputs at t-1, t-2, t-3, t-4
    ("joint_velocity", 36),  # at t, t-1, t-2
    ("command", 3),  # forward, lateral (m/s), yaw rate (rad/s)
)
OBS_DIM = sum(size for _, size in OBS_BLOCKS)
ACTION_DIM = len(JOINT_NAMES)
COMMAND_DIM = dict(OBS_BLOCKS)["command"]
N_ACTION_HISTORY = 4
N_VELOCITY_HISTORY = 3


def obs_slices() -> dict[str, slice]:
    """Where each block sits in the observation vector."""
    out, start = {}, 0
    for name, size in OBS_BLOCKS:
        out[name] = slice(start, start + size)
        start += size
    return out


def obs_names() -> list[str]:
    """One name per observation dimension, for datasets and checks of the layout."""
    names = ["base_height"]
    names += [f"orientation_{a}" for a in ("roll", "pitch", "yaw")]
    names += [f"linear_velocity_{a}" for a in "xyz"]
    names += [f"angular_velocity_{a}" for a in "xyz"]
    names += [f"joint_position_{j}" for j in JOINT_NAMES]
    names += [f"action_t-{k}_{j}" for k in range(1, N_ACTION_HISTORY + 1) for j in JOINT_NAMES]
    names += [f"joint_velocity_t-{k}_{j}" for k in range(N_VELOCITY_HISTORY) for j in JOINT_NAMES]
    names += ["command_forward", "command_lateral", "command_yaw_rate"]
    return names


assert OBS_DIM == 109 and len(obs_names()) == OBS_DIM
