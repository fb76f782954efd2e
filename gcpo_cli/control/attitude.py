"""Roll and pitch for the controller from noisy observations: a complementary filter.

The observation's attitude carries the randomisation's noise (0.1 rad per step at full strength,
independent at every 2.5 ms step), and the force stance's attitude law turned it into ~25 rad/s^2
of demanded body acceleration at every step. Its base rates are far quieter (0.07 rad/s). So the
estimate integrates the measured rates (as Euler-angle rates) and mixes the measured attitude in
with time constant tau: the attitude noise reaches it divided by ~sqrt(2 tau / dt) (~9 at 0.1 s),
and on clean observations it follows the attitude to within the integration's error.
"""

from __future__ import annotations

import numpy as np


class AttitudeFilter:
    """Per-environment roll and pitch estimates, ``(rpy, omega) -> rpy`` with roll and pitch
    replaced by the estimate (yaw passes through); an environment's first call after ``reset``
    starts the estimate at its measurement."""

    def __init__(self, num_envs: int, dt: float, tau: float) -> None:
        self.dt, self.gain = dt, min(dt / tau, 1.0)
        self.estimate = np.zeros((num_envs, 2))
        self.fresh = np.ones(num_envs, dtype=bool)

    def reset(self, env_ids: np.ndarray) -> None:
        self.fresh[env_ids] = True

    def __call__(self, rpy: np.ndarray, omega: np.ndarray) -> np.ndarray:
        roll, pitch = self.estimate[:, 0], self.estimate[:, 1]
        cr, sr, tp = np.cos(roll), np.sin(roll), np.tan(pitch)
        wx, wy, wz = omega[:, 0], omega[:, 1], omega[:, 2]
        rates = np.column_stack([wx + tp * (sr * wy + cr * wz), cr * wy - sr * wz])  # ZYX Euler
        predicted = self.estimate + rates * self.dt
        self.estimate = predicted + self.gain * (rpy[:, :2] - predicted)
        self.estimate[self.fresh] = rpy[self.fresh, :2]
        self.fresh[:] = False
        out = rpy.copy()
        out[:, :2] = self.estimate
        return out
