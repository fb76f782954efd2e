"""The vector-env protocol: what every environment of this package takes and returns, declared once.

An environment of N instances (``BatchedANYmalEnv`` in this process, ``ProcessVectorEnv`` over
worker processes, or a wrapper of either such as the comparison task's ``ForwardSprint``) offers,
as rsl_rl's ``VecEnv`` does, arrays with a leading axis N (row i is instance i):

- ``reset(seed=None, options=None) -> (obs, {})``; ``options={"command": (N, 3)}`` replaces the
  drawn commands;
- ``step(actions) -> (obs, reward, terminated, truncated, info)``: ``actions`` are (N, ACTION_DIM)
  joint position targets, clipped to the joint limits; the four arrays are :data:`STEP`, the
  ``info`` keys :data:`INFO` at every step plus :data:`FINAL` in a step where an episode ended
  (gymnasium's same-step autoreset: ``obs`` is then already the next episode's first);
- ``set_curriculum(noise_scale, reward_scale)``: the trainer's s_c and k_c, each in [0, 1];
- ``set_command(command)``: (N, 3) forward, lateral (m/s) and yaw rate (rad/s), mid-episode;
- ``push(env_ids, force, duration)``: world forces (k, 3) N on the listed bases for (k,) s;
- ``cost_names`` (``KAPPA_NAMES``) and ``eta_names`` (``ETA_NAMES``): the columns of ``costs``
  and ``eta``. The observation's blocks are ``OBS_BLOCKS`` (``gcpo env-info`` lists them).

The in-process env builds its ``info`` from :data:`INFO`, and the worker processes' shared table
and the parent's ``info`` are laid out from it, so a new field is one entry there: its ``read``
takes the value from the step's :class:`StepRecord`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gcpo_cli.env.layout import ACTION_DIM, OBS_BLOCKS, OBS_DIM, obs_names, obs_slices
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES, REWARD_NAMES, RHO_NAMES, EnvConfig
from gcpo_cli.robot import FOOT_NAMES

if TYPE_CHECKING:
    from gcpo_cli.sim.base import SimState

# what a consumer of the env (rl/, evaluate/) reads sizes and column names from
__all__ = [
    "ACTION_DIM",
    "ETA_NAMES",
    "FINAL",
    "INFO",
    "KAPPA_NAMES",
    "OBS_BLOCKS",
    "OBS_DIM",
    "STEP",
    "Field",
    "StepRecord",
    "obs_names",
    "obs_slices",
    "reward_term_names",
    "step_info",
]


@dataclass(frozen=True)
class StepRecord:
    """What one control step of the batched env produced, before any instance is reset.

    ``state``, ``torque`` and ``joint_target`` are the env's own arrays, overwritten in place
    by a reset later in the same step: a field that keeps them copies them."""

    state: SimState
    observation: np.ndarray  # (N, OBS_DIM) float64, noise-free
    command: np.ndarray  # (N, 3) the command this step's reward answered
    joint_target: np.ndarray  # (N, ACTION_DIM) the filtered target sent to the drives
    torque: np.ndarray  # (N, ACTION_DIM) the last substep's torque
    joint_acceleration: np.ndarray  # (N, ACTION_DIM) over the step
    contact_threshold: float  # N of normal force above which a foot is in contact
    reward_terms: dict[str, np.ndarray]
    costs: np.ndarray
    eta: np.ndarray
    termination_cause: np.ndarray


@dataclass(frozen=True)
class Field:
    """One per-instance quantity of a step: (N, *shape) of ``dtype``.

    ``dtype`` object is text (one string per instance, mostly empty); ``dtype`` dict is a
    mapping of the reward terms' names (:func:`reward_term_names`) to (N,) float64 arrays."""

    name: str
    shape: tuple[int, ...]
    dtype: type
    doc: str
    read: Callable[[StepRecord], Any] | None = None  # the batched env's value, from its step

    @property
    def width(self) -> int:
        """Numbers per instance, as a row of the workers' float64 table holds them."""
        return math.prod(self.shape)


STEP: tuple[Field, ...] = (
    Field("obs", (OBS_DIM,), np.float32, "the observation (OBS_BLOCKS), noise included"),
    Field("reward", (), np.float32, "the sum of reward_terms"),
    Field("terminated", (), bool, "an eta term or a fall ended the episode"),
    Field("truncated", (), bool, "the time limit ended it, no eta raised"),
)

_LINEAR, _ANGULAR = obs_slices()["linear_velocity"], obs_slices()["angular_velocity"]
_TWIST = [_LINEAR.start, _LINEAR.start + 1, _ANGULAR.start + 2]  # v_x, v_y, w_z (base frame)

INFO: tuple[Field, ...] = (
    Field(
        "costs",
        (len(KAPPA_NAMES),),
        np.float64,
        "kappa costs C_i in KAPPA_NAMES order; C_i > 0 breaks term i",
        lambda r: r.costs,
    ),
    Field(
        "reward_terms",
        (),
        dict,
        "the weighted reward terms by name; they sum to reward",
        lambda r: r.reward_terms,
    ),
    Field(
        "eta",
        (len(ETA_NAMES),),
        bool,
        "eta no-go flags in ETA_NAMES order (fall last); any ends the episode",
        lambda r: r.eta,
    ),
    Field(
        "termination_cause",
        (),
        object,
        "the raised eta names joined by ',', '' where the episode goes on",
        lambda r: r.termination_cause,
    ),
    Field(
        "torque",
        (ACTION_DIM,),
        np.float64,
        "joint torques (N m) the drives applied at the last substep",
        lambda r: r.torque.copy(),
    ),
    Field(
        "joint_target",
        (ACTION_DIM,),
        np.float64,
        "what the actuator was asked to track: the action, noised and filtered",
        lambda r: r.joint_target.copy(),
    ),
    Field(
        "base_twist",
        (3,),
        np.float64,
        "true forward, lateral velocity (m/s) and yaw rate (rad/s), base frame",
        lambda r: r.observation[:, _TWIST],
    ),
    Field(
        "command",
        (3,),
        np.float64,
        "the command base_twist answers (before a resample or reset)",
        lambda r: r.command,
    ),
    Field(
        "contacts",
        (len(FOOT_NAMES),),
        bool,
        "feet on the ground (normal force above sim.contact_threshold)",
        lambda r: r.state.foot_force > r.contact_threshold,
    ),
    Field(
        "joint_position",
        (ACTION_DIM,),
        np.float64,
        "true joint positions (rad), for evaluation traces",
        lambda r: r.state.q.copy(),
    ),
    Field(
        "joint_velocity",
        (ACTION_DIM,),
        np.float64,
        "true joint velocities (rad/s)",
        lambda r: r.state.qd.copy(),
    ),
    Field(
        "joint_acceleration",
        (ACTION_DIM,),
        np.float64,
        "joint accelerations (rad/s^2) over the step, as the constraints checked them",
        lambda r: r.joint_acceleration,
    ),
)

FINAL: tuple[Field, ...] = (
    Field("final_obs", (OBS_DIM,), np.float32, "the observation before the reset, every row"),
    Field("_final_obs", (), bool, "the instances whose episode ended (rows of final_obs to use)"),
)


def step_info(record: StepRecord) -> dict[str, Any]:
    """A step's ``info`` from what it produced, field by field in :data:`INFO` order."""
    return {f.name: f.read(record) for f in INFO}


def reward_term_names(cfg: EnvConfig) -> list[str]:
    """The keys of ``info['reward_terms']`` for this config, in a fixed order."""
    names = list(REWARD_NAMES)
    if cfg.constraints.rho_enabled:
        names += [f"rho_{n}" for n in RHO_NAMES]
    if cfg.constraints.recovery_enabled:
        names.append("recovery")
    return names
