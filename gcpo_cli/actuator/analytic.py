"""Analytic actuators, batched over (N, 12) joints.

``IdealPD`` is the textbook actuator, tau = kp (q* - q) - kd dq. ``SeaDrive`` stands in for the
real ANYdrive, which the paper models with an actuator network because the ideal PD behaves
differently (paper, "Simulation"): the same PD law, but the target arrives a few control steps
late, the torque follows its command through a first-order bandwidth lag, the motor cannot give
full torque near top speed, and gear friction takes its share before the torque reaches the joint.
Both return the torque before the environment's torque scaling s_t and its +-35 Nm clip.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gcpo_cli.hydra_configs import from_group


class IdealPD:
    """tau = kp (q* - q) - kd dq, evaluated at every physics substep."""

    hold = False  # re-evaluated on every substep, like a PD running faster than the policy

    def __init__(self, kp: float | np.ndarray, kd: float | np.ndarray) -> None:
        self.kp, self.kd = kp, kd

    def reset(self, env_ids: np.ndarray, q: np.ndarray) -> None:
        """Stateless."""

    def __call__(self, target, q, qd, dt) -> np.ndarray:
        return self.kp * (target - q) - self.kd * qd


@dataclass(frozen=True)
class SeaParams:
    """The drive's keys of ``actuator`` (sea), every one required: conf/actuator/sea.yaml holds
    the values and what each means."""

    kp: float
    kd: float
    delay_steps: int
    bandwidth_hz: float
    peak_torque: float
    full_torque_speed: float
    max_speed: float
    coulomb_friction: float
    viscous_friction: float
    friction_smoothing: float

    @classmethod
    def from_config(cls, cfg: Mapping) -> SeaParams:
        """From the whole ``actuator`` group, whose other keys (type, torque_limit ...) are the
        environment's."""
        drive = {k: cfg[k] for k in cls.__dataclass_fields__ if k in cfg}
        return from_group(cls, drive, "actuator")


class SeaDrive:
    """The stand-in for the real series-elastic drive; state per instance, (N, 12)."""

    hold = True  # one torque per control step, held over the substeps

    def __init__(
        self, params: SeaParams, num_envs: int, feedforward: np.ndarray | None = None
    ) -> None:
        self.p = params
        self.feedforward = np.zeros(12) if feedforward is None else feedforward  # Nm, (12,)
        self._targets = np.zeros((num_envs, params.delay_steps + 1, 12))  # newest first
        self._motor = np.zeros((num_envs, 12))  # torque the motor currently produces

    def reset(self, env_ids: np.ndarray, q: np.ndarray) -> None:
        self._targets[env_ids] = q[:, None, :]
        self._motor[env_ids] = 0.0

    def torque_limit(self, qd: np.ndarray, torque: np.ndarray) -> np.ndarray:
        """Available motor torque: full up to ``full_torque_speed``, falling to zero at
        ``max_speed`` when the torque drives the motion; braking torque stays at the peak."""
        p = self.p
        falloff = np.clip((p.max_speed - np.abs(qd)) / (p.max_speed - p.full_torque_speed), 0, 1)
        motoring = torque * qd > 0
        return np.where(motoring, p.peak_torque * falloff, p.peak_torque)

    def friction(self, qd: np.ndarray) -> np.ndarray:
        p = self.p
        return p.coulomb_friction * np.tanh(qd / p.friction_smoothing) + p.viscous_friction * qd

    def __call__(self, target, q, qd, dt) -> np.ndarray:
        p = self.p
        self._targets[:, 1:] = self._targets[:, :-1]
        self._targets[:, 0] = target
        command = p.kp * (self._targets[:, -1] - q) - p.kd * qd + self.feedforward
        alpha = (dt / (dt + 1.0 / (2 * np.pi * p.bandwidth_hz)))[:, None]
        motor = self._motor + alpha * (command - self._motor)
        limit = self.torque_limit(qd, motor)
        self._motor = np.clip(motor, -limit, limit)
        return self._motor - self.friction(qd)
