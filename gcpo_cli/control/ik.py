"""Analytic inverse kinematics of the ANYmal leg, batched, and the leg Jacobian.

The leg is HAA about x, then HFE and KFE about parallel y axes. HAA is fixed by the leg's
lateral offset (constant in the hip frame); HFE and KFE then solve a planar two-link chain in
the hip frame's x-z plane, where a rotation about y by t is multiplication by e^{-it} of
x + iz. The knee branch nearest the nominal pose is taken (ANYmal's "X" stance).
"""

from __future__ import annotations

import numpy as np

from gcpo_cli.robot.description import RobotDescription

_CHAINS: dict[str, tuple[np.ndarray, ...]] = {}  # robot digest -> its legs' IK constants


def _chain(robot: RobotDescription) -> tuple[np.ndarray, ...]:
    """The legs' IK constants as (4, ...) arrays, once per robot."""
    found = _CHAINS.get(robot.digest())
    if found is not None:
        return found
    legs = robot.legs
    haa = np.stack([leg.haa_origin for leg in legs])  # (4, 3)
    hfe = np.stack([leg.hfe_origin for leg in legs])
    kfe = np.stack([leg.kfe_origin for leg in legs])
    foot = np.stack([leg.foot_in_shank for leg in legs])
    lateral = hfe[:, 1] + kfe[:, 1] + foot[:, 1]
    k = kfe[:, 0] + 1j * kfe[:, 2]
    f = foot[:, 0] + 1j * foot[:, 2]
    if len(_CHAINS) > 64:  # randomised robots: a few hundred distinct ones in a long run
        _CHAINS.clear()
    found = _CHAINS[robot.digest()] = (haa, hfe, lateral, k, f)
    return found


def leg_ik(robot: RobotDescription, feet: np.ndarray) -> np.ndarray:
    """Joint positions (N, 12) that put the feet at ``feet`` (N, 4, 3), base frame; the four
    legs at once (one numpy call per step of the solution, not four: 4x fewer calls for the
    trot, which solves three times a control step)."""
    n = feet.shape[0]
    haa_origin, hfe_origin, lateral, k, f = _chain(robot)
    nominal_kfe = robot.nominal_q.reshape(4, 3)[:, 2]
    d = feet - haa_origin  # (N, 4, 3)
    r = np.maximum(np.hypot(d[..., 1], d[..., 2]), np.abs(lateral) + 1e-9)
    phi = np.arctan2(d[..., 2], d[..., 1])
    # y' = dy cos a + dz sin a = lateral; of the two roots keep the one with the foot below
    spread = np.arccos(np.clip(lateral / r, -1.0, 1.0))
    cand_a, cand_b = phi + spread, phi - spread
    z_a = -d[..., 1] * np.sin(cand_a) + d[..., 2] * np.cos(cand_a)
    z_b = -d[..., 1] * np.sin(cand_b) + d[..., 2] * np.cos(cand_b)
    haa = np.where(z_a < z_b, cand_a, cand_b)
    haa = (haa + np.pi) % (2 * np.pi) - np.pi
    z_hip = -d[..., 1] * np.sin(haa) + d[..., 2] * np.cos(haa)
    target = (d[..., 0] - hfe_origin[:, 0]) + 1j * (z_hip - hfe_origin[:, 2])
    cos_rel = (np.abs(target) ** 2 - np.abs(k) ** 2 - np.abs(f) ** 2) / (2 * np.abs(k) * np.abs(f))
    rel = np.arccos(np.clip(cos_rel, -1.0, 1.0))
    base_angle = np.angle(f) - np.angle(k)
    kfe_a = (base_angle - rel + np.pi) % (2 * np.pi) - np.pi
    kfe_b = (base_angle + rel + np.pi) % (2 * np.pi) - np.pi
    kfe = np.where(np.abs(kfe_a - nominal_kfe) < np.abs(kfe_b - nominal_kfe), kfe_a, kfe_b)
    hfe = np.angle(k + np.exp(-1j * kfe) * f) - np.angle(target)
    q = np.stack([haa, (hfe + np.pi) % (2 * np.pi) - np.pi, kfe], axis=2)
    return q.reshape(n, 12)


def joint_path_derivatives(
    q: np.ndarray, before: np.ndarray, after: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The joint speed and acceleration of a path through ``before``, ``q``, ``after`` (central
    differences one step ``dt`` apart). The IK's angles are wrapped to [-pi, pi]: where a step
    crosses the wrap (a robot collapsed onto its knees, feet far off their reach, with a swing
    path folding a hip past pi; measured under the paper's randomisation), the difference is
    taken the short way round, not as ~2 pi / dt^2 (targets of 1,400 rad went to the drives)."""
    qd, qdd = (after - before) / (2 * dt), (after - 2 * q + before) / dt**2
    ahead, back = after - q, before - q
    crossed = (np.abs(ahead) > np.pi) | (np.abs(back) > np.pi)
    if np.any(crossed):
        ahead, back = (ahead + np.pi) % (2 * np.pi) - np.pi, (back + np.pi) % (2 * np.pi) - np.pi
        qd = np.where(crossed, (ahead - back) / (2 * dt), qd)
        qdd = np.where(crossed, (ahead + back) / dt**2, qdd)
    return qd, qdd
