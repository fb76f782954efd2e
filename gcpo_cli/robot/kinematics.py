"""Batched leg kinematics from the description: feet, link centres of mass, their velocities,
the feet's Jacobians.

Every quantity is in the base frame and relative to the base (add the base pose and twist for
world values). One compiled call per batch (numba, :func:`_legs`) instead of a simulator query
per instance.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np

from gcpo_cli.robot.names import LEG_NAMES, LINK_KINDS

if TYPE_CHECKING:  # the description imports this module for its own forward kinematics
    from gcpo_cli.robot.description import RobotDescription


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (numpy's own, and np.stack of the three components, are
    several times slower on small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a, b))
    out[..., 0], out[..., 1], out[..., 2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    return out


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
    """Forward kinematics and velocities for q, qd of shape (N, 12), joint order of the robot
    (without qd: velocities zero)."""
    q = np.ascontiguousarray(q, dtype=float).reshape(-1, 12)
    qd = np.zeros_like(q) if qd is None else np.ascontiguousarray(qd, dtype=float).reshape(-1, 12)
    feet, feet_vel, com, com_vel = _legs(
        g.haa, g.hfe, g.kfe, g.foot, g.link_com, g.link_mass, g.base_com, g.base_mass, q, qd
    )
    return LegState(feet, feet_vel, com, com_vel)


# -- the compiled kernel --------------------------------------------------------------------
# Every control step of every environment and of the trot controller (its Jacobians: six calls)
# runs this. As ~45 numpy calls on (N, 4, 3) arrays it cost 180 us at the periodic evaluation's
# 6 instances and 270 us at a worker's 32, nearly all of it per-call overhead; compiled, 5 and
# 12 us (BENCHMARKS.md "Training throughput"). Three-vectors are tuples, so nothing is
# allocated per leg. Each leg: HAA about x, then HFE and KFE about y (the description's axes).
_inline = numba.njit(cache=True, inline="always")


@_inline
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_inline
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@_inline
def _scale(k, a):
    return (k * a[0], k * a[1], k * a[2])


@_inline
def _cross3(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_inline
def _rot_x(c, s, v):
    return (v[0], c * v[1] - s * v[2], s * v[1] + c * v[2])


@_inline
def _rot_y(c, s, v):
    return (c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2])


@_inline
def _vec(a):
    return (a[0], a[1], a[2])


@_inline
def _hip(trig, v):  # the hip frame's rotation: HAA
    return _rot_x(trig[0], trig[1], v)


@_inline
def _thigh(trig, v):  # HAA then HFE
    return _rot_x(trig[0], trig[1], _rot_y(trig[2], trig[3], v))


@_inline
def _shank(trig, v):  # HAA, HFE, KFE
    return _rot_x(trig[0], trig[1], _rot_y(trig[2], trig[3], _rot_y(trig[4], trig[5], v)))


@numba.njit(cache=True)
def _legs(haa, hfe, kfe, foot, link_com, link_mass, base_com, base_mass, q, qd):
    n = q.shape[0]
    feet, feet_vel = np.empty((n, 4, 3)), np.empty((n, 4, 3))
    com, com_vel = np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        total = base_mass[i]
        c = _scale(base_mass[i], _vec(base_com[i]))
        cv = (0.0, 0.0, 0.0)
        for leg in range(4):
            m0, m1, m2 = link_mass[i, leg, 0], link_mass[i, leg, 1], link_mass[i, leg, 2]
            total += m0 + m1 + m2
            j = 3 * leg
            c0, s0 = np.cos(q[i, j]), np.sin(q[i, j])
            c1, s1 = np.cos(q[i, j + 1]), np.sin(q[i, j + 1])
            c2, s2 = np.cos(q[i, j + 2]), np.sin(q[i, j + 2])
            trig = (c0, s0, c1, s1, c2, s2)
            o1 = _vec(haa[i, leg])  # joint origins
            o2 = _add(o1, _hip(trig, _vec(hfe[i, leg])))
            o3 = _add(o2, _thigh(trig, _vec(kfe[i, leg])))
            f = _add(o3, _shank(trig, _vec(foot[i, leg])))
            p0 = _add(o1, _hip(trig, _vec(link_com[i, leg, 0])))  # link centres of mass
            p1 = _add(o2, _thigh(trig, _vec(link_com[i, leg, 1])))
            p2 = _add(o3, _shank(trig, _vec(link_com[i, leg, 2])))
            c = _add(c, _add(_scale(m0, p0), _add(_scale(m1, p1), _scale(m2, p2))))
            # A point carried by link k moves at S_k x p - T_k, with the running sums
            # S_k = sum_{j<=k} w_j and T_k = sum_{j<=k} w_j x o_j over the joints above it; the
            # HFE and KFE axes are both the hip frame's y axis
            y = (0.0, c0, s0)
            w0, w1, w2 = (qd[i, j], 0.0, 0.0), _scale(qd[i, j + 1], y), _scale(qd[i, j + 2], y)
            s_a, t_a = w0, _cross3(w0, o1)
            s_b, t_b = _add(s_a, w1), _add(t_a, _cross3(w1, o2))
            s_c, t_c = _add(s_b, w2), _add(t_b, _cross3(w2, o3))
            fv = _sub(_cross3(s_c, f), t_c)
            for k in range(3):
                feet[i, leg, k], feet_vel[i, leg, k] = f[k], fv[k]
            cv = _add(cv, _scale(m0, _sub(_cross3(s_a, p0), t_a)))
            cv = _add(cv, _scale(m1, _sub(_cross3(s_b, p1), t_b)))
            cv = _add(cv, _scale(m2, _sub(_cross3(s_c, p2), t_c)))
        for k in range(3):
            com[i, k], com_vel[i, k] = c[k] / total, cv[k] / total
    return feet, feet_vel, com, com_vel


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
