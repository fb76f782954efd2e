"""Zero-moment point (cart-table model) and the support polygon of the feet in contact."""

from __future__ import annotations

import numpy as np


def zmp_cart_table(com: np.ndarray, com_acc: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """ZMP on flat ground (z = 0): u = c_xy - c_z / (g + c''_z) * c''_xy. Shapes (N, 3) -> (N, 2).

    gravity is the magnitude per instance, (N,). In flight (g + c''_z -> 0) the ZMP is undefined;
    the denominator is held at >= 0.1 g so that the value, and any cost built on it, stays finite.
    """
    denom = np.maximum(gravity + com_acc[:, 2], 0.1 * gravity)
    return com[:, :2] - (com[:, 2] / denom)[:, None] * com_acc[:, :2]


_PAIRS = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))
# Each triangle as three directed edges, written with the pair index and a sign (i<j pairs).
_TRIANGLE_EDGES = (
    ((0, 1), (3, 1), (1, -1)),
    ((0, 1), (4, 1), (2, -1)),
    ((1, 1), (5, 1), (2, -1)),
    ((3, 1), (5, 1), (4, -1)),
)
_TRIANGLE_FEET = ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3))
# the same as index arrays, so that the four triangles are tested in one pass (the function
# runs at every control step, and at the training's 32 instances per process its cost was the
# number of numpy calls, not their size)
_I, _J = np.array(_PAIRS).T
_EDGE = np.array([[k for k, _ in edges] for edges in _TRIANGLE_EDGES])  # (4, 3) pair index
_SIGN = np.array([[sign for _, sign in edges] for edges in _TRIANGLE_EDGES], dtype=float)
_FEET = np.array(_TRIANGLE_FEET)  # (4, 3)


def distance_to_support(point: np.ndarray, feet_xy: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """Distance (N,) from a ground point (N, 2) to the convex hull of the feet in contact.

    0 inside. The hull is the union of the triangles of contact feet (Caratheodory): the point
    is inside one when the cross products d_i x d_j (d_i = foot_i - point) around it share a
    sign. Outside, the nearest hull point lies on a segment between two contact feet or on a
    foot. Both are exact with fixed index sets. No foot in contact gives +inf.
    """
    d = feet_xy - point[:, None, :]  # (N, 4, 2)
    di, dj = d[:, _I], d[:, _J]  # (N, 6, 2)
    cross = di[..., 0] * dj[..., 1] - di[..., 1] * dj[..., 0]  # (N, 6)
    signed = cross[:, _EDGE] * _SIGN  # (N, 4 triangles, 3 edges)
    same = (signed >= 0).all(axis=2) | (signed <= 0).all(axis=2)
    area = np.abs(signed[..., 0] + signed[..., 1] + signed[..., 2]) > 1e-12
    inside = (same & area & contact[:, _FEET].all(axis=2)).any(axis=1)
    seg = dj - di
    length2 = np.maximum(np.sum(seg * seg, axis=2), 1e-12)
    t = np.clip(-np.sum(di * seg, axis=2) / length2, 0.0, 1.0)
    seg_dist = np.linalg.norm(di + t[..., None] * seg, axis=2)
    seg_dist = np.where(contact[:, _I] & contact[:, _J], seg_dist, np.inf)
    foot_dist = np.where(contact, np.linalg.norm(d, axis=2), np.inf)
    nearest = np.minimum(seg_dist.min(axis=1), foot_dist.min(axis=1))
    return np.where(inside, 0.0, nearest)
