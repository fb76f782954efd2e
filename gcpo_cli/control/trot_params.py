"""The trot controller's parameters (``conf/controller/*.yaml``), and their speed schedule.

Every field is a key of the ``controller`` config group, without a default: the YAML is the one
source of the values, and its comments say what each gain does and what was measured when it
was chosen (BENCHMARKS.md "Reference controller").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gcpo_cli.errors import require
from gcpo_cli.hydra_configs import from_group


@dataclass(frozen=True)
class TrotParams:
    """The ``controller`` group's keys, every one required: conf/controller/trot.yaml holds the
    values and says what each does and why it was chosen."""

    name: str
    period: float
    duty: float
    clearance: float
    swing_profile: str
    height: float
    raibert_gain: float
    stance_gain: float
    attitude_gain: float
    swing_pitch_gain: float
    attitude_damping: float
    gravity_compensation: float
    velocity_integral: float
    integral_limit: float
    yaw_gain: float
    acceleration: float
    centring_gain: float
    fast: dict[str, float]
    slow_speed: float
    fast_speed: float
    stand_below: float
    lateral_force_gain: float
    yaw_force_gain: float
    force_integral: float
    force_integral_limit: float
    force_gain_speed: float
    force_gain_floor: float
    lateral_stance_feedback: float
    swing_feedforward: float
    swing_inertia: tuple[float, float, float]
    swing_feedforward_fade: float
    landing_gain: float
    liftoff_damping_fade: float
    stance_mode: str
    touchdown_depth: float
    attitude_filter_s: float
    balance: dict[str, float]

    @classmethod
    def from_config(cls, group: Mapping) -> TrotParams:
        """From the ``controller`` group, as plain Python values: an OmegaConf ``fast`` raised
        and caught a missing-key error inside ``scheduled`` at every control step (0.9 ms)."""
        from omegaconf import DictConfig, OmegaConf

        if isinstance(group, DictConfig):
            group = OmegaConf.to_container(group, resolve=True)
        return from_group(cls, group, "controller")

    def __post_init__(self) -> None:
        profiles = list(SWING_PROFILES)
        require(
            self.swing_profile in profiles,
            "controller.swing_profile",
            self.swing_profile,
            f"one of {profiles}",
        )
        require(
            self.stance_mode in STANCE_MODES,
            "controller.stance_mode",
            self.stance_mode,
            f"one of {list(STANCE_MODES)}",
        )
        require(
            self.attitude_filter_s >= 0,
            "controller.attitude_filter_s",
            self.attitude_filter_s,
            "a time constant >= 0 s (0: the attitude as observed)",
        )
        from gcpo_cli.control.balance import BalanceParams

        BalanceParams.of(self.balance)  # a missing or unknown key fails here, before any run
        unknown = sorted(set(self.fast) - set(SCHEDULED))
        require(not unknown, "controller.fast", unknown, f"gains among {list(SCHEDULED)}")
        speeds = [self.slow_speed, self.fast_speed]
        require(
            0 <= speeds[0] < speeds[1],
            "controller.slow_speed/fast_speed",
            speeds,
            "0 <= slow < fast",
        )

    def scheduled(self, speed: np.ndarray) -> dict[str, np.ndarray]:
        """Each scheduled gain at forward speeds ``speed`` (N,), as (N, 1) columns."""
        w = np.clip((np.abs(speed) - self.slow_speed) / (self.fast_speed - self.slow_speed), 0, 1)
        out = {}
        for key in SCHEDULED:
            slow = getattr(self, key)
            out[key] = (slow + w * (float(self.fast.get(key, slow)) - slow))[:, None]
        return out


# The swing path's shapes (``swing_profile``): lift, x-y (gcpo_cli/control/trot.py).
SWING_PROFILES = {
    "cosine": ("cosine", "cubic"),
    "smooth_lift": ("smooth", "cubic"),
    "smooth_xy": ("cosine", "quintic"),
    "smooth": ("smooth", "quintic"),
    "cosine_xy": ("cosine", "cosine"),
}

# How stance legs carry the body: on the drives' position springs (kinematic foot targets, plus
# fed-forward forces) or as force sources (gcpo_cli/control/balance.py).
STANCE_MODES = ("position", "force")

SCHEDULED = (
    "period",
    "stance_gain",
    "raibert_gain",
    "velocity_integral",
    "integral_limit",
    "attitude_damping",
    "acceleration",
    "swing_feedforward",
    "swing_pitch_gain",
    "landing_gain",
    "clearance",
)
