"""Zero-moment point (cart-table model) and the support polygon of the feet in contact."""

from __future__ import annotations

import numba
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
# (tuples: the compiled function below takes them as constants, and can then be cached)
_I, _J = tuple(i for i, _ in _PAIRS), tuple(j for _, j in _PAIRS)
_EDGE = tuple(tuple(k for k, _ in edges) for edges in _TRIANGLE_EDGES)  # (4, 3) pair index
_SIGN = tuple(tuple(float(sign) for _, sign in edges) for edges in _TRIANGLE_EDGES)
_FEET = _TRIANGLE_FEET  # (4, 3)


# Compiled: it runs at every control step, and as ~25 numpy calls on (N, 6, 2) arrays it cost
# ~110 us per step whatever N, nearly all per-call overhead (BENCHMARKS.md "Training
# throughput"); compiled, a few microseconds.
@numba.njit(cache=True)
def distance_to_support(point: np.ndarray, feet_xy: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """Distance (N,) from a ground point (N, 2) to the convex hull of the feet in contact.

    0 inside. The hull is the union of the triangles of contact feet (Caratheodory): the point
    is inside one when the cross products d_i x d_j (d_i = foot_i - point) around it share a
    sign. Outside, the nearest hull point lies on a segment between two contact feet or on a
    foot. Both are exact with fixed index sets. No foot in contact gives +inf.
    """
    n = point.shape[0]
    out = np.empty(n)
    d = np.empty((4, 2))
    cross = np.empty(6)
    for i in range(n):
        for f in range(4):
            d[f, 0], d[f, 1] = feet_xy[i, f, 0] - point[i, 0], feet_xy[i, f, 1] - point[i, 1]
        for k in range(6):
            a, b = _I[k], _J[k]
            cross[k] = d[a, 0] * d[b, 1] - d[a, 1] * d[b, 0]
        inside = False
        for tri in range(4):
            s0 = cross[_EDGE[tri][0]] * _SIGN[tri][0]
            s1 = cross[_EDGE[tri][1]] * _SIGN[tri][1]
            s2 = cross[_EDGE[tri][2]] * _SIGN[tri][2]
            same = (s0 >= 0 and s1 >= 0 and s2 >= 0) or (s0 <= 0 and s1 <= 0 and s2 <= 0)
            feet_down = contact[i, _FEET[tri][0]] and contact[i, _FEET[tri][1]]
            if same and abs(s0 + s1 + s2) > 1e-12 and feet_down and contact[i, _FEET[tri][2]]:
                inside = True
        if inside:
            out[i] = 0.0
            continue
        nearest = np.inf
        for k in range(6):
            a, b = _I[k], _J[k]
            if contact[i, a] and contact[i, b]:
                sx, sy = d[b, 0] - d[a, 0], d[b, 1] - d[a, 1]
                length2 = max(sx * sx + sy * sy, 1e-12)
                t = min(max(-(d[a, 0] * sx + d[a, 1] * sy) / length2, 0.0), 1.0)
                ex, ey = d[a, 0] + t * sx, d[a, 1] + t * sy
                nearest = min(nearest, np.sqrt(ex * ex + ey * ey))
        for f in range(4):
            if contact[i, f]:
                nearest = min(nearest, np.sqrt(d[f, 0] * d[f, 0] + d[f, 1] * d[f, 1]))
        out[i] = nearest
    return out
