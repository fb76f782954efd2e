"""Zero-moment point (cart-table model) and the support polygon of the feet in contact."""

from __future__ import annotations

import itertools

import numpy as np

_TRIANGLES = np.array(list(itertools.combinations(range(4), 3)))  # (4, 3)
_PAIRS = np.array(list(itertools.combinations(range(4), 2)) + [(i, i) for i in range(4)])


def zmp_cart_table(com: np.ndarray, com_acc: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """ZMP on flat ground (z = 0): u = c_xy - c_z / (g + c''_z) * c''_xy. Shapes (N, 3) -> (N, 2).

    gravity is the magnitude per instance, (N,). In flight (g + c''_z -> 0) the ZMP is undefined;
    the denominator is held at >= 0.1 g so that the value, and any cost built on it, stays finite.
    """
    denom = np.maximum(gravity + com_acc[:, 2], 0.1 * gravity)
    return com[:, :2] - (com[:, 2] / denom)[:, None] * com_acc[:, :2]


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def distance_to_support(point: np.ndarray, feet_xy: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """Distance (N,) from a ground point (N, 2) to the convex hull of the feet in contact.

    0 inside. The hull is the union of the triangles of contact feet (Caratheodory), and outside
    it the nearest hull point lies on a segment between two contact feet, so both are exact with
    fixed index sets. No foot in contact gives +inf.
    """
    a, b, c = (feet_xy[:, _TRIANGLES[:, k]] for k in range(3))  # (N, 4, 2)
    p = point[:, None, :]
    d1, d2, d3 = _cross2(b - a, p - a), _cross2(c - b, p - b), _cross2(a - c, p - c)
    inside_tri = ((d1 >= 0) & (d2 >= 0) & (d3 >= 0)) | ((d1 <= 0) & (d2 <= 0) & (d3 <= 0))
    area = np.abs(_cross2(b - a, c - a)) > 1e-12
    tri_ok = contact[:, _TRIANGLES].all(axis=2) & area
    inside = np.any(inside_tri & tri_ok, axis=1)

    s, e = feet_xy[:, _PAIRS[:, 0]], feet_xy[:, _PAIRS[:, 1]]  # (N, 10, 2)
    seg = e - s
    length2 = np.sum(seg * seg, axis=2)
    t = np.clip(np.sum((p - s) * seg, axis=2) / np.maximum(length2, 1e-12), 0.0, 1.0)
    dist = np.linalg.norm(p - (s + t[..., None] * seg), axis=2)
    pair_ok = contact[:, _PAIRS[:, 0]] & contact[:, _PAIRS[:, 1]]
    nearest = np.min(np.where(pair_ok, dist, np.inf), axis=1)
    return np.where(inside, 0.0, nearest)
