"""What "a step violates a constraint" means, defined once for every stage that reports rates.

A control step violates κ term i when the environment's cost C_i for it (``info["costs"][:, i]``,
each computed against the κ limits of ``conf/constraints``: joint speed, joint acceleration,
foot region, ZMP, foot contacts) is positive. ``gen-reference``'s summary, ``train``'s
``violation_rate_*`` columns, ``rollout``'s summary, ``evaluate``'s tables and the plots' shares
all count with :func:`kappa_violated` on those costs, so no stage can measure against another
limit than the environment enforces. A step counts once however many joints or feet break the
term (per joint sample a rate would be up to 12 times smaller).

The η (no-go) limits are looser; how often a run comes near termination is reported separately
and always under an ``eta_`` name (:func:`eta_exceeded`), never under the κ label.
"""

from __future__ import annotations

import numpy as np

from gcpo_cli.env.settings import KAPPA_NAMES, Constraints

ETA_JOINT_TERMS = ("joint_speed", "joint_acceleration")  # the η terms measurable from a trace


def kappa_violated(costs: np.ndarray) -> np.ndarray:
    """(..., 5) bool: the step broke κ term i (its cost C_i > 0), in ``KAPPA_NAMES`` order."""
    return np.asarray(costs) > 0


def kappa_rates(costs: np.ndarray, counted: np.ndarray | None = None) -> dict[str, float]:
    """Fraction of the ``counted`` steps (bool, costs' leading shape; all when None) at which
    each κ term was violated; NaN when no step is counted."""
    flags = kappa_violated(costs).reshape(-1, len(KAPPA_NAMES))
    if counted is not None:
        flags = flags[np.asarray(counted, dtype=bool).reshape(-1)]
    if len(flags) == 0:
        return {name: float("nan") for name in KAPPA_NAMES}
    return {name: float(flags[:, j].mean()) for j, name in enumerate(KAPPA_NAMES)}


def eta_exceeded(qd: np.ndarray, qdd: np.ndarray, c: Constraints) -> dict[str, np.ndarray]:
    """(...) bool per η joint term: any joint beyond the η (termination) limit at that step."""
    return {
        "joint_speed": (np.abs(qd) > c.eta.joint_speed).any(-1),
        "joint_acceleration": (np.abs(qdd) > c.eta.joint_acceleration).any(-1),
    }


def kappa_limit_text(c: Constraints) -> dict[str, str]:
    """Each κ term's limit in words, for table captions and column headers."""
    x, y, z = (f"{v:g}" for v in c.kappa.foot_region)
    return {
        "joint_speed": f"|q̇| > {c.kappa.joint_speed:g} rad/s",
        "joint_acceleration": f"|q̈| > {c.kappa.joint_acceleration:g} rad/s²",
        "foot_region": f"foot outside ±({x}, {y}, {z}) m of nominal",
        "zmp": f"ZMP > {c.zmp_support_margin:g} m outside support",
        "foot_contacts": "< 3 feet down, two on one side",
    }


def eta_limit_text(c: Constraints) -> dict[str, str]:
    return {
        "joint_speed": f"|q̇| > {c.eta.joint_speed:g} rad/s",
        "joint_acceleration": f"|q̈| > {c.eta.joint_acceleration:g} rad/s²",
    }
