"""The paper's constraint terms, one function per table row and degree, over batched arrays.

rho (soft) terms are added to the reward, kappa (hard) terms form the cost vector C_i, eta
(no-go) terms end the episode. Limits come from ``conf/constraints``.
"""

from __future__ import annotations

import numpy as np

# -- shared pieces ---------------------------------------------------------------------------


def _excess_squared(x: np.ndarray, limit: float) -> np.ndarray:
    """||max(|x| - limit, 0)||^2 over the joints."""
    return (np.maximum(np.abs(x) - limit, 0.0) ** 2).sum(axis=1)


def outside_region(
    feet_base: np.ndarray, nominal: np.ndarray, half_extents: np.ndarray
) -> np.ndarray:
    """bool(f_i not in R_i), (N, 4): the region is a box around the nominal foot, base frame."""
    return (np.abs(feet_base - nominal) > half_extents).any(axis=2)


def _region_cost(
    feet_base: np.ndarray, nominal: np.ndarray, half_extents: np.ndarray
) -> np.ndarray:
    """sum_i bool(f_i not in R_i) ||f_i^0 - f_i||^2."""
    dist2 = ((feet_base - nominal) ** 2).sum(axis=2)
    return (outside_region(feet_base, nominal, half_extents) * dist2).sum(axis=1)


# -- rho: soft constraints, added to the reward ----------------------------------------------


def rho_joint_speed(qd: np.ndarray, limit: float) -> np.ndarray:
    return _excess_squared(qd, limit)


def rho_joint_acceleration(qdd: np.ndarray, limit: float) -> np.ndarray:
    return _excess_squared(qdd, limit)


def rho_foot_clearance(foot_height: np.ndarray, foot_vel: np.ndarray, desired: float) -> np.ndarray:
    """sum_i (f_h,i - f_h^des)^2 ||v_f,i||^2: a moving foot should be at the desired height."""
    return ((foot_height - desired) ** 2 * (foot_vel * foot_vel).sum(axis=2)).sum(axis=1)


def rho_foot_region(feet_base, nominal, half_extents) -> np.ndarray:
    return _region_cost(feet_base, nominal, half_extents)


# -- kappa: hard constraints, the cost vector --------------------------------------------------


def kappa_joint_speed(qd: np.ndarray, limit: float) -> np.ndarray:
    return _excess_squared(qd, limit)


def kappa_joint_acceleration(qdd: np.ndarray, limit: float) -> np.ndarray:
    return _excess_squared(qdd, limit)


def kappa_foot_region(feet_base, nominal, half_extents) -> np.ndarray:
    return _region_cost(feet_base, nominal, half_extents)


def kappa_zmp(
    zmp: np.ndarray, com_xy: np.ndarray, support_distance: np.ndarray, margin: float
) -> np.ndarray:
    """bool(u not in S) ||u - C||^2: S dilated by ``margin``, C on the ground."""
    return (support_distance > margin) * ((zmp - com_xy) ** 2).sum(axis=1)


def kappa_foot_contacts(contact: np.ndarray) -> np.ndarray:
    """1 when fewer than 3 feet touch and both feet of one side do (LF&LH or RF&RH)."""
    lf, rf, lh, rh = contact[:, 0], contact[:, 1], contact[:, 2], contact[:, 3]
    same_side = (lf & lh) | (rf & rh)
    return ((contact.sum(axis=1) < 3) & same_side).astype(float)


# -- eta: no-go constraints, terminate ---------------------------------------------------------


def eta_joint_speed(qd: np.ndarray, limit: float) -> np.ndarray:
    return (np.abs(qd) > limit).any(axis=1)


def eta_joint_acceleration(qdd: np.ndarray, limit: float) -> np.ndarray:
    return (np.abs(qdd) > limit).any(axis=1)


def eta_foot_region(feet_base, nominal, half_extents) -> np.ndarray:
    return outside_region(feet_base, nominal, half_extents).any(axis=1)


def eta_zmp(zmp: np.ndarray, com_xy: np.ndarray, max_distance: float) -> np.ndarray:
    d = zmp - com_xy
    return np.sqrt((d * d).sum(axis=1)) > max_distance


def eta_foot_contacts(contact: np.ndarray, min_contacts: int) -> np.ndarray:
    return contact.sum(axis=1) < min_contacts


def recovery_reward(cost: np.ndarray, cost_prev: np.ndarray, bonus: np.ndarray) -> np.ndarray:
    """Bonus for each kappa term that returns to zero cost right after a violation, (N,)."""
    recovered = (cost_prev > 0) & (cost <= 0)
    return recovered @ bonus
