"""Analytic inverse kinematics of the ANYmal leg, batched, and the leg Jacobian.

The leg is HAA about x, then HFE and KFE about parallel y axes. HAA is fixed by the leg's
lateral offset (constant in the hip frame); HFE and KFE then solve a planar two-link chain in
the hip frame's x-z plane, where a rotation about y by t is multiplication by e^{-it} of
x + iz. The knee branch nearest the nominal pose is taken (ANYmal's "X" stance).
"""

from __future__ import annotations

import numpy as np

from gcpo_cli.robot.description import RobotDescription


def leg_ik(robot: RobotDescription, feet: np.ndarray) -> np.ndarray:
    """Joint positions (N, 12) that put the feet at ``feet`` (N, 4, 3), base frame."""
    n = feet.shape[0]
    q = np.empty((n, 4, 3))
    nominal = robot.nominal_q.reshape(4, 3)
    for i, leg in enumerate(robot.legs):
        d = feet[:, i] - leg.haa_origin
        lateral = leg.hfe_origin[1] + leg.kfe_origin[1] + leg.foot_in_shank[1]
        r = np.maximum(np.hypot(d[:, 1], d[:, 2]), abs(lateral) + 1e-9)
        phi = np.arctan2(d[:, 2], d[:, 1])
        # y' = dy cos a + dz sin a = lateral; of the two roots keep the one with the foot below
        spread = np.arccos(np.clip(lateral / r, -1.0, 1.0))
        cands = [phi + spread, phi - spread]
        z_down = [-d[:, 1] * np.sin(a) + d[:, 2] * np.cos(a) for a in cands]
        haa = np.where(z_down[0] < z_down[1], cands[0], cands[1])
        haa = (haa + np.pi) % (2 * np.pi) - np.pi
        z_hip = -d[:, 1] * np.sin(haa) + d[:, 2] * np.cos(haa)
        target = (d[:, 0] - leg.hfe_origin[0]) + 1j * (z_hip - leg.hfe_origin[2])
        k = leg.kfe_origin[0] + 1j * leg.kfe_origin[2]
        f = leg.foot_in_shank[0] + 1j * leg.foot_in_shank[2]
        cos_rel = (np.abs(target) ** 2 - abs(k) ** 2 - abs(f) ** 2) / (2 * abs(k) * abs(f))
        rel = np.arccos(np.clip(cos_rel, -1.0, 1.0))
        base_angle = np.angle(f) - np.angle(k)
        kfe_a, kfe_b = base_angle - rel, base_angle + rel
        kfe_a, kfe_b = ((x + np.pi) % (2 * np.pi) - np.pi for x in (kfe_a, kfe_b))
        kfe = np.where(np.abs(kfe_a - nominal[i, 2]) < np.abs(kfe_b - nominal[i, 2]), kfe_a, kfe_b)
        hfe = np.angle(k + np.exp(-1j * kfe) * f) - np.angle(target)
        q[:, i] = np.stack([haa, (hfe + np.pi) % (2 * np.pi) - np.pi, kfe], axis=1)
    return q.reshape(n, 12)
