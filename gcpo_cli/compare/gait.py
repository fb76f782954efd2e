"""What the learnt behaviour looks like, in numbers: the gait summary of a final policy.

The paper tells its simulators apart by gait (RaiSim gallops, the PyBullet policy pushes with its
hind legs while the front legs are not used, MuJoCo struggles). Per leg this reports the duty
factor (share of steps in contact), touchdowns per second, and the RMS joint speed; a leg counts
as used when its joints move at ``used_joint_speed`` rad/s RMS or more, so a leg that is held
still, whether it rests on the ground or hangs, does not.
"""

from __future__ import annotations

import numpy as np
import torch

from gcpo_cli.robot import JOINT_NAMES

LEGS = tuple(name.split("_")[0] for name in JOINT_NAMES[::3])  # LF, RF, LH, RH


def run_policy(policy, env, steps: int, seed: int) -> dict[str, np.ndarray]:
    """The deterministic policy (its mean) for ``steps`` in every instance; (T, N, ...) arrays."""
    obs, _ = env.reset(seed=seed)
    rec = {k: [] for k in ("v_forward", "contacts", "joint_velocity", "fell")}
    for _ in range(steps):
        with torch.no_grad():
            action = policy.mean(torch.as_tensor(obs)).numpy()
        obs, _, terminated, _, info = env.step(action)
        rec["v_forward"].append(info["base_twist"][:, 0])
        rec["contacts"].append(info["contacts"])
        rec["joint_velocity"].append(info["joint_velocity"])
        rec["fell"].append(terminated)
    return {k: np.asarray(v) for k, v in rec.items()}


def gait_summary(trace: dict[str, np.ndarray], dt: float, used_joint_speed: float) -> dict:
    """Mean forward speed, falls and the per-leg figures from :func:`run_policy`'s trace."""
    contacts = trace["contacts"].astype(bool)  # (T, N, 4)
    steps, n = contacts.shape[:2]
    touchdowns = (contacts[1:] & ~contacts[:-1]).sum(axis=(0, 1))
    qd = trace["joint_velocity"].reshape(steps, n, 4, 3)
    speed = np.sqrt(np.mean(qd**2, axis=(0, 1, 3)))
    legs = {
        leg: {
            "duty_factor": float(contacts[..., i].mean()),
            "touchdowns_per_s": float(touchdowns[i] / (n * steps * dt)),
            "joint_speed_rms": float(speed[i]),
            "used": bool(speed[i] >= used_joint_speed),
        }
        for i, leg in enumerate(LEGS)
    }
    return {
        "mean_forward_speed": float(trace["v_forward"].mean()),
        "falls": int(trace["fell"].sum()),
        "seconds": steps * dt,
        "legs": legs,
        "legs_used": [leg for leg, v in legs.items() if v["used"]],
    }
