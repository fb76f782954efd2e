"""The seven reward terms of the paper's reward table, one function each, over batched arrays.

Each returns the un-weighted term, shape (N,); the environment multiplies by its coefficient.
Where the table leaves a detail open, the choice is stated in the docstring (see README).
"""

from __future__ import annotations

import numpy as np


def logistic_kernel(x: np.ndarray) -> np.ndarray:
    """K(x) = 1 / (e^x + 2 + e^-x): 1/4 at x = 0, falling off symmetrically."""
    x = np.minimum(np.maximum(x, -50.0), 50.0)  # np.clip's, without its wrappers' cost
    return 1.0 / (np.exp(x) + 2.0 + np.exp(-x))


def linear_velocity(v_base: np.ndarray, command: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """K(c (v_base - V_lin)): kernel of the base-frame velocity error's norm, V_lin = (Vx, Vy, 0),
    its argument scaled by c (``kernel_scale``; the paper leaves it open). Unscaled, a robot
    standing under a 0.5 m/s command earns K(0.5) = 0.235 of the term's 0.25: walking adds
    almost nothing. With c = 4 standing earns K(2) = 0.105 and the trot K(~0.6) = 0.23."""
    err = v_base.copy()
    err[:, :2] -= command[:, :2]
    return logistic_kernel(scale * np.sqrt((err * err).sum(axis=1)))


def angular_velocity(w_base: np.ndarray, command: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """K(c (w_base - V_ang)): kernel of the angular-velocity error's norm, V_ang = (0, 0, yaw
    rate). A trotting body rocks at ~0.5 rad/s in roll and pitch, so a steep kernel here would
    pay standing still; c stays 1 by default."""
    err = w_base.copy()
    err[:, 2] -= command[:, 2]
    return logistic_kernel(scale * np.sqrt((err * err).sum(axis=1)))


def torque(tau: np.ndarray) -> np.ndarray:
    """||tau||^2 of the applied joint torques."""
    return (tau * tau).sum(axis=1)


def foot_acceleration(foot_vel: np.ndarray, foot_vel_prev: np.ndarray) -> np.ndarray:
    """sum_i ||v_foot,i,t - v_foot,i,t-1||^2, world frame."""
    return ((foot_vel - foot_vel_prev) ** 2).sum(axis=(1, 2))


def foot_slip(foot_vel: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """||v_foot||^2 summed over the feet in contact (a swinging foot does not slip)."""
    return ((foot_vel * foot_vel).sum(axis=2) * contact).sum(axis=1)


def smoothness(q: np.ndarray, q_prev: np.ndarray) -> np.ndarray:
    """||J_t - J_t-1||^2 of the joint positions, as the table writes it."""
    return ((q - q_prev) ** 2).sum(axis=1)


def orientation(rpy: np.ndarray) -> np.ndarray:
    """||O - (0, 0, O_z)||^2: roll^2 + pitch^2; heading is free."""
    return rpy[:, 0] ** 2 + rpy[:, 1] ** 2
