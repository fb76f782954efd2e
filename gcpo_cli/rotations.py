"""Batched rotation helpers (quaternions are x, y, z, w as in PyBullet)."""

from __future__ import annotations

import numpy as np


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions -> (N, 3, 3) rotation matrices (body to world)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    m = np.empty((q.shape[0], 3, 3))
    m[:, 0, 0] = 1 - 2 * (yy + zz)
    m[:, 0, 1] = 2 * (xy - wz)
    m[:, 0, 2] = 2 * (xz + wy)
    m[:, 1, 0] = 2 * (xy + wz)
    m[:, 1, 1] = 1 - 2 * (xx + zz)
    m[:, 1, 2] = 2 * (yz - wx)
    m[:, 2, 0] = 2 * (xz - wy)
    m[:, 2, 1] = 2 * (yz + wx)
    m[:, 2, 2] = 1 - 2 * (xx + yy)
    return m


def matrix_to_euler(m: np.ndarray) -> np.ndarray:
    """(N, 3, 3) -> (N, 3) roll, pitch, yaw, ZYX convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    rpy = np.empty((m.shape[0], 3))  # filled in place: np.stack costs more at these sizes
    rpy[:, 0] = np.arctan2(m[:, 2, 1], m[:, 2, 2])
    rpy[:, 1] = np.arcsin(np.minimum(np.maximum(-m[:, 2, 0], -1.0), 1.0))
    rpy[:, 2] = np.arctan2(m[:, 1, 0], m[:, 0, 0])
    return rpy


def euler_to_quat(rpy: np.ndarray) -> np.ndarray:
    """(N, 3) roll, pitch, yaw (ZYX) -> (N, 4) quaternions x, y, z, w."""
    hr, hp, hy = rpy[:, 0] / 2, rpy[:, 1] / 2, rpy[:, 2] / 2
    cr, sr, cp, sp, cy, sy = np.cos(hr), np.sin(hr), np.cos(hp), np.sin(hp), np.cos(hy), np.sin(hy)
    return np.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        axis=-1,
    )


def to_body(rot: np.ndarray, v: np.ndarray) -> np.ndarray:
    """World vectors (N, ..., 3) into the body frame given body-to-world rotations (N, 3, 3)."""
    if v.ndim == 2:
        return np.einsum("nji,nj->ni", rot, v)
    return np.einsum("nji,nkj->nki", rot, v)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a * b of (N, 4) quaternions x, y, z, w."""
    ax, ay, az, aw = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
    bx, by, bz, bw = b[:, 0], b[:, 1], b[:, 2], b[:, 3]
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    return q * np.array([-1.0, -1.0, -1.0, 1.0])
