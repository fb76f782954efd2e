"""What the environment needs from a physics engine, for a batch of robot instances.

Everything above this interface is simulator-agnostic; a backend only moves bodies and reports
their state as arrays with a leading batch dimension. Poses are of the base *link frame* (the
URDF origin), not of the base's centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gcpo_cli.robot import RobotDescription, kinematics


@dataclass
class SimState:
    """State of every instance after a step; world frame unless named otherwise."""

    base_pos: np.ndarray  # (N, 3)
    base_quat: np.ndarray  # (N, 4) x, y, z, w
    base_rot: np.ndarray  # (N, 3, 3) the same orientation as a body-to-world matrix
    base_lin_vel: np.ndarray  # (N, 3) of the base link frame origin
    base_ang_vel: np.ndarray  # (N, 3)
    q: np.ndarray  # (N, 12)
    qd: np.ndarray  # (N, 12)
    foot_pos: np.ndarray  # (N, 4, 3) foot sphere centres
    foot_vel: np.ndarray  # (N, 4, 3)
    foot_force: np.ndarray  # (N, 4) summed normal contact force with the ground
    com_pos: np.ndarray  # (N, 3) whole-body centre of mass
    com_vel: np.ndarray  # (N, 3)


def state_from_base(
    geometry,
    base_pos: np.ndarray,
    base_quat: np.ndarray,
    rot: np.ndarray,
    base_vel: np.ndarray,
    base_ang_vel: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    foot_force: np.ndarray,
) -> SimState:
    """The full state from what an engine reports (base link pose as quaternion and matrix,
    twist, joints, foot forces): feet and the centre of mass follow from the description's
    batched kinematics, which matches the engines' own link states to 1e-6 and costs far less
    than querying them."""
    legs = kinematics.legs(geometry, q, qd)
    rot_t = rot.transpose(0, 2, 1)
    feet, feet_vel = legs.feet @ rot_t, legs.feet_vel @ rot_t
    com, com_vel = (legs.com[:, None] @ rot_t)[:, 0], (legs.com_vel[:, None] @ rot_t)[:, 0]
    w = base_ang_vel
    return SimState(
        base_pos=base_pos,
        base_quat=base_quat,
        base_rot=rot,
        base_lin_vel=base_vel,
        base_ang_vel=w,
        q=q,
        qd=qd,
        foot_pos=base_pos[:, None, :] + feet,
        foot_vel=base_vel[:, None, :] + kinematics.cross(w[:, None, :], feet) + feet_vel,
        foot_force=foot_force,
        com_pos=base_pos + com,
        com_vel=base_vel + kinematics.cross(w, com) + com_vel,
    )


@dataclass(frozen=True)
class View:
    """A free camera looking at ``target`` (world, m), in MuJoCo's convention so that both
    engines show the same picture: it looks along azimuth ``azimuth_deg`` (0: +x, 90: +y) and
    elevation ``elevation_deg`` (negative: down), from ``distance`` m; ``fov_deg`` is vertical."""

    target: tuple[float, float, float]
    distance: float
    azimuth_deg: float
    elevation_deg: float
    fov_deg: float
    width: int
    height: int

    def forward(self) -> np.ndarray:
        """The unit direction the camera looks along."""
        az, el = np.radians(self.azimuth_deg), np.radians(self.elevation_deg)
        return np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])

    def eye(self) -> np.ndarray:
        return np.asarray(self.target, dtype=float) - self.distance * self.forward()


class Simulator(Protocol):
    """A batch of independent worlds, each holding one robot on flat ground."""

    num_envs: int

    def build(self, env_ids: np.ndarray, robots: list[RobotDescription]) -> None:
        """(Re)create the robot of each listed instance from its description."""

    def reset_state(
        self,
        env_ids: np.ndarray,
        base_pos: np.ndarray,
        base_quat: np.ndarray,
        base_lin_vel: np.ndarray,
        base_ang_vel: np.ndarray,
        q: np.ndarray,
        qd: np.ndarray,
    ) -> None:
        """Teleport the listed instances to a state; clears pending external forces."""

    def set_gravity(self, env_ids: np.ndarray, gravity: np.ndarray) -> None:
        """Gravity vectors (k, 3) in m/s^2."""

    def set_time_step(self, env_ids: np.ndarray, dt: np.ndarray) -> None:
        """Physics step (k,) in s."""

    def apply_base_force(
        self, env_ids: np.ndarray, force: np.ndarray, duration: np.ndarray
    ) -> None:
        """Push the base at its centre of mass with world forces (k, 3) N for (k,) s."""

    def step(self, torques: np.ndarray) -> SimState:
        """Apply torques (N, 12), advance every instance by its time step, return the state."""

    def read(self, env_ids: np.ndarray | None = None) -> SimState:
        """The state of every instance, or of the listed ones."""

    def camera_image(self, env_id: int, view: View) -> np.ndarray:
        """One instance's picture (height, width, 3) uint8, for ``gcpo render`` only: nothing
        that steps or reads the simulation calls it."""

    def close(self) -> None:
        """Release the engine."""
