"""The trot's swing-foot path shapes (``controller.swing_profile``): a lift over the swing phase
s in [0, 1] and an x-y path from lift-off to touchdown that leaves and meets the ground at the
stance feet's speed. Measured: none of the smoother shapes cut the κ joint-acceleration
violations (BENCHMARKS.md "a swing path with smooth ends")."""

from __future__ import annotations

import numpy as np


def cosine_lift(s: np.ndarray, clearance: float) -> np.ndarray:
    """Foot lift at swing phases ``s``: h (1 - cos 2 pi s) / 2, zero speed at both ends but a
    vertical acceleration that jumps from 0 to 2 pi^2 h / T^2 at lift-off and touchdown."""
    return clearance * (1.0 - np.cos(2 * np.pi * s)) / 2


def smooth_lift(s: np.ndarray, clearance: float) -> np.ndarray:
    """Foot lift 64 h s^3 (1 - s)^3: h at mid-swing, zero speed and acceleration at both ends,
    so the lift starts and ends without the jump in acceleration the drives must follow."""
    return 64.0 * clearance * s**3 * (1.0 - s) ** 3


def cubic_xy(s: np.ndarray, start: np.ndarray, speed: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Cubic Hermite from ``start`` to ``end`` with the end tangents ``speed`` (per unit ``s``,
    the ground's): continuous speed at lift-off and touchdown, a jump in acceleration."""
    return (
        (2 * s**3 - 3 * s**2 + 1) * start
        + (s**3 - 2 * s**2 + s) * speed
        + (3 * s**2 - 2 * s**3) * end
        + (s**3 - s**2) * speed
    )


def quintic_xy(s: np.ndarray, start: np.ndarray, speed: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Quintic Hermite from ``start`` to ``end``, end tangents ``speed`` and zero end
    accelerations: the swing leaves and meets a stance foot's constant speed without a jump in
    acceleration."""
    s3, s4, s5 = s**3, s**4, s**5
    return (
        (1 - 10 * s3 + 15 * s4 - 6 * s5) * start
        + (s - 6 * s3 + 8 * s4 - 3 * s5) * speed
        + (10 * s3 - 15 * s4 + 6 * s5) * end
        + (-4 * s3 + 7 * s4 - 3 * s5) * speed
    )


def cosine_xy(s: np.ndarray, start: np.ndarray, speed: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The ground's motion ``start + speed s`` plus the rest of the way on a half cosine: the
    end speeds of the Hermites with a peak acceleration of pi^2 / 2 (4.9) times the distance
    beyond the ground's instead of the cubic's 6, at the cost of the same end jumps."""
    return start + speed * s + (end - start - speed) * (1.0 - np.cos(np.pi * s)) / 2


LIFTS = {"cosine": cosine_lift, "smooth": smooth_lift}
XY_PATHS = {"cubic": cubic_xy, "quintic": quintic_xy, "cosine": cosine_xy}
