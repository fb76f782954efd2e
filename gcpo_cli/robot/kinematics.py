"""Batched leg kinematics from the description: feet, link centres of mass, their velocities,
the feet's Jacobians.

Every quantity is in the base frame and relative to the base (add the base pose and twist for
world values). Batched over instances and legs at once, so reading a robot's feet and centre of
mass costs a few array operations per batch instead of a simulator query per instance.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gcpo_cli.robot.names import LEG_NAMES, LINK_KINDS

if TYPE_CHECKING:  # the description imports this module for its own forward kinematics
    from gcpo_cli.robot.description import RobotDescription

_X = np.array([1.0, 0.0, 0.0])


def rot_x(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    m = np.zeros((*np.shape(angle), 3, 3))
    m[..., 0, 0] = 1.0
    m[..., 1, 1], m[..., 1, 2], m[..., 2, 1], m[..., 2, 2] = c, -s, s, c
    return m


def rot_y(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    m = np.zeros((*np.shape(angle), 3, 3))
    m[..., 1, 1] = 1.0
    m[..., 0, 0], m[..., 0, 2], m[..., 2, 0], m[..., 2, 2] = c, s, -s, c
    return m


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (numpy's own is several times slower on small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _mv(m: np.ndarray, v: np.ndarray) -> np.ndarray:
    return (m @ v[..., None])[..., 0]


@dataclass
class Geometry:
    """Per-instance leg geometry, (N, 4, 3) origins in parent frames, as arrays."""

    haa: np.ndarray
    hfe: np.ndarray
    kfe: np.ndarray
    foot: np.ndarray  # foot centre in the shank frame
    link_com: np.ndarray  # (N, 4, 3 links, 3) in each link's own frame
    link_mass: np.ndarray  # (N, 4, 3)
    base_com: np.ndarray  # (N, 3) in the base frame
    base_mass: np.ndarray  # (N,)

    @classmethod
    def of(cls, robots: Sequence[RobotDescription]) -> Geometry:
        n = len(robots)
        g = cls(
            *(np.zeros((n, 4, 3)) for _ in range(4)),
            np.zeros((n, 4, 3, 3)),
            np.zeros((n, 4, 3)),
            np.zeros((n, 3)),
            np.zeros(n),
        )
        g.set(np.arange(n), robots)
        return g

    def set(self, ids: Sequence[int], robots: Sequence[RobotDescription]) -> None:
        for i, robot in zip(ids, robots, strict=True):
            for k, leg in enumerate(robot.legs):
                self.haa[i, k], self.hfe[i, k] = leg.haa_origin, leg.hfe_origin
                self.kfe[i, k], self.foot[i, k] = leg.kfe_origin, leg.foot_in_shank
                for j, kind in enumerate(LINK_KINDS):
                    link = robot.link_index(LEG_NAMES[k], kind)
                    self.link_com[i, k, j] = robot.com(link)
                    self.link_mass[i, k, j] = robot.mass(link)
            self.base_com[i], self.base_mass[i] = robot.com(0), robot.mass(0)

    def subset(self, ids: np.ndarray) -> Geometry:
        return Geometry(*(getattr(self, f)[ids] for f in self.__dataclass_fields__))


@dataclass
class LegState:
    feet: np.ndarray  # (N, 4, 3) foot centres, base frame
    feet_vel: np.ndarray  # (N, 4, 3) their velocity from joint motion, base frame
    com: np.ndarray  # (N, 3) whole-body centre of mass, base frame
    com_vel: np.ndarray  # (N, 3) its velocity from joint motion, base frame


def legs(g: Geometry, q: np.ndarray, qd: np.ndarray | None = None) -> LegState:
    """Forward kinematics and velocities for q, qd of shape (N, 12), joint order of the robot."""
    n = q.shape[0]
    q = q.reshape(n, 4, 3)
    r1 = rot_x(q[..., 0])
    r2 = r1 @ rot_y(q[..., 1])
    r3 = r2 @ rot_y(q[..., 2])
    o1 = g.haa
    o2 = o1 + _mv(r1, g.hfe)
    o3 = o2 + _mv(r2, g.kfe)
    feet = o3 + _mv(r3, g.foot)
    coms = np.stack(
        [
            o1 + _mv(r1, g.link_com[:, :, 0]),
            o2 + _mv(r2, g.link_com[:, :, 1]),
            o3 + _mv(r3, g.link_com[:, :, 2]),
        ],
        axis=2,
    )  # (N, 4, 3 links, 3)
    total = g.base_mass + g.link_mass.sum(axis=(1, 2))
    com = (
        g.base_mass[:, None] * g.base_com + np.einsum("nlk,nlkj->nj", g.link_mass, coms)
    ) / total[:, None]
    if qd is None:
        zeros = np.zeros_like(feet)
        return LegState(feet, zeros, com, np.zeros_like(com))
    qd = qd.reshape(n, 4, 3)
    axes = np.stack([np.broadcast_to(_X, o1.shape), r1[..., :, 1], r2[..., :, 1]], axis=2)
    origins = np.stack([o1, o2, o3], axis=2)
    # A point carried by link k moves at sum_{j<=k} w_j x (p - o_j) = S_k x p - T_k, with the
    # running sums S_k = sum_{j<=k} w_j and T_k = sum_{j<=k} w_j x o_j over the joints above it.
    spin = axes * qd[..., None]  # joint angular velocities w_j, (N, 4, joint, 3)
    s_k = np.cumsum(spin, axis=2)
    t_k = np.cumsum(cross(spin, origins), axis=2)
    feet_vel = cross(s_k[:, :, 2], feet) - t_k[:, :, 2]
    link_vel = cross(s_k, coms) - t_k
    com_vel = np.einsum("nlk,nlkx->nx", g.link_mass, link_vel) / total[:, None]
    return LegState(feet, feet_vel, com, com_vel)


def foot_jacobians(g: Geometry, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """d(foot position)/d(joint angle) per leg, (N, 4, 3 coords, 3 joints), central differences.
    Here, below the actuator models (the drives' gravity feed-forward) and the trot controller."""
    jac = np.empty((q.shape[0], 4, 3, 3))
    for j in range(3):
        step = np.zeros((4, 3))
        step[:, j] = eps
        plus = legs(g, q + step.reshape(12)).feet
        minus = legs(g, q - step.reshape(12)).feet
        jac[..., j] = (plus - minus) / (2 * eps)
    return jac
