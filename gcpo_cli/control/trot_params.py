"""The trot controller's parameters (``conf/controller/*.yaml``), and their speed schedule.

Every field is a key of the ``controller`` config group; the comments say what each gain does
and what was measured when it was chosen (BENCHMARKS.md "Reference controller").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gcpo_cli.errors import require


@dataclass(frozen=True)
class TrotParams:
    period: float = 0.3  # s, one full gait cycle
    duty: float = 0.7  # fraction of the period each foot is on the ground (> 0.5: overlap)
    clearance: float = 0.05  # m, swing height above the ground
    height: float = 0.45  # m, desired base height
    raibert_gain: float = 0.05  # s, touchdown shift per m/s of velocity error
    stance_gain: float = 0.5  # extra stance-foot speed per m/s of velocity error
    attitude_gain: float = 1.5  # feet rotated against the measured roll/pitch, per rad
    # the same for the pitch of swing feet; 1.0 places them for the body's actual pitch (level
    # ground), more over-corrects: a nose-down body then drives the front swing foot into the
    # ground early (measured at 0.8 m/s: 1.0 instead of 1.5 cut the eta joint-acceleration
    # spikes at touchdown from 32 to 7 in 4 x 9 s)
    swing_pitch_gain: float = 1.5
    attitude_damping: float = 0.0  # s, the same per rad/s of roll/pitch rate
    gravity_compensation: float = 0.3  # share of the weight fed forward through J^T F / k_p
    velocity_integral: float = 1.0  # 1/s, integral of the velocity error in the stance speed
    integral_limit: float = 0.2  # m/s, the most the integral term may add to the stance speed
    # extra stance turning per rad/s of yaw-rate error; off, because the yaw rate oscillates at
    # the gait frequency and 1.0 was measured to turn the robot the wrong way
    yaw_gain: float = 0.0
    acceleration: float = 1.0  # m/s^2 (and rad/s^2): the controller ramps towards the command
    # touchdown shifted sideways against the measured mean lateral offset of all four feet from
    # nominal: without it the feet are left behind in lateral walking and leave the eta region
    centring_gain: float = 0.5
    # Gain scheduling on the ramped forward command |v_x|: the gains above hold up to
    # slow_speed, the values in ``fast`` from fast_speed on, linearly blended between. One set
    # did not serve both: gains that track 0.5 m/s to 0.1 m/s RMS bounce the robot off the
    # ground (all feet in the air) at 0.8 m/s.
    fast: dict[str, float] = field(default_factory=dict)
    slow_speed: float = 0.5  # m/s
    fast_speed: float = 0.8  # m/s
    # Below this ramped command (every axis, m/s and rad/s) with a zero command, the clock stops
    # at the next phase with all four feet down and the robot stands still; 0: always stepping.
    # A trot that steps in place at a zero command teaches a clone that cannot tell standing
    # still (where it ends up) from stepping (what the data shows): measured, such clones stood
    # when a command came after a stop.
    stand_below: float = 0.0
    # Stance forces: the ground forces a lateral-velocity and a yaw-rate error call for, shared
    # over the stance feet and fed forward as -J^T F / k_p like the weight. Through PD drives at
    # k_p 48 the stance legs are a lateral spring that, under the body's mass, resonates near
    # 0.7 Hz: at a 2-3 Hz gait, foot targets moved sideways do not move the body (measured:
    # the stance feet moved against their targets and a 0.5 rad/s yaw command turned it 0.0).
    lateral_force_gain: float = 0.0  # N per m/s of lateral velocity error
    yaw_force_gain: float = 0.0  # N m per rad/s of yaw-rate error
    # integral action on both: the forces act on e + force_integral * int(e), the integral
    # bounded to +-force_integral_limit (m/s, rad/s), so a steady command is reached in full
    force_integral: float = 0.0  # 1/s
    force_integral_limit: float = 0.5
    # the force gains fade with the ramped forward command, to force_gain_floor of their value
    # at force_gain_speed and beyond: gains that hold a turn in place to 0.03 rad/s RMS
    # (200 N m s/rad) threw a 0.8 m/s trot off its feet, whose own yaw sway is ~0.5 rad/s RMS
    force_gain_speed: float = 0.0  # m/s; 0: no fading
    force_gain_floor: float = 1.0
    # the share of the stance-speed feedback (stance_gain, velocity_integral) applied sideways;
    # through the soft lateral spring the body's response to stance-foot motion at the gait
    # frequency is inverted, so this feedback runs away (measured: 0.3 m/s lateral rolled the
    # robot over at 2 m/s); the lateral force takes its place
    lateral_stance_feedback: float = 1.0
    # Swing feed-forward: the joint offset (I q_dd + k_d q_d) / k_p that lets the PD drives
    # follow the swing path, I a rough inertia of the leg about each joint (HAA, HFE, KFE;
    # kg m^2). Without it, at 0.8 m/s on actuator=sea the hip lagged its swing target by
    # 0.3 rad (the thigh's 1.7 kg at ~0.2 m under ~100 rad/s^2, and the drive's damping,
    # explain it): the front foot swung through late, landed at ~2 m/s, bounced, and fewer
    # than two feet were down on 17 % of steps. A share of it, scheduled with speed (``fast``):
    # the full offset threw a 0.8 m/s trot off its feet, 0.4 of it one walking sideways.
    swing_feedforward: float = 0.0
    swing_inertia: tuple[float, float, float] = (0.05, 0.12, 0.02)
    # the share of the swing over which the feed-forward fades in after lift-off and out before
    # touchdown: unfaded, the targets jumped by up to ~0.9 rad in one step there, and a policy
    # cloned from such data did not walk (BENCHMARKS.md "Reference controller")
    swing_feedforward_fade: float = 0.0
    # s: late in the swing (from mid-swing, ramped in over a fifth of it) the swing foot's target
    # is raised by this much per m/s that its hip falls (base heave and pitch rate)
    landing_gain: float = 0.0
    name: str = "trot"  # the config group's option name (evaluate tells agents apart by it)

    def __post_init__(self) -> None:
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


SCHEDULED = (
    "stance_gain",
    "raibert_gain",
    "velocity_integral",
    "integral_limit",
    "attitude_damping",
    "acceleration",
    "swing_feedforward",
    "swing_pitch_gain",
    "landing_gain",
)
