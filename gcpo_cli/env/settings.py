"""The environment's settings, read once from the composed Hydra config and checked.

Every bound is checked here so that bad input fails before any simulator starts, with the key,
the value and what was accepted (see :class:`gcpo_cli.errors.ConfigError`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gcpo_cli.actuator.checks import check as check_actuator
from gcpo_cli.env.layout import OBS_BLOCKS
from gcpo_cli.errors import require
from gcpo_cli.robot import RobotDescription

KAPPA_NAMES = ("joint_speed", "joint_acceleration", "foot_region", "zmp", "foot_contacts")
ETA_NAMES = (*KAPPA_NAMES, "fall")  # a terminal check per kappa term, then the fall
REWARD_NAMES = (
    "linear_velocity",
    "angular_velocity",
    "torque",
    "foot_acceleration",
    "foot_slip",
    "smoothness",
    "orientation",
)
RHO_NAMES = ("joint_speed", "joint_acceleration", "foot_clearance", "foot_region")
BACKENDS = ("pybullet", "mujoco")  # RaiSim, the paper's main engine, is not on PyPI


def _number(value: Any) -> bool:
    """A finite int or float: NaN and Inf pass no range check (hypothesis found Inf did)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and np.isfinite(value)


def _range(cfg: Mapping, key: str, low: float, high: float = np.inf) -> tuple[float, float]:
    value = cfg.get("range")
    ok = value is not None and len(value) == 2 and all(_number(v) for v in value)
    ok = ok and low <= value[0] <= value[1] <= high
    require(ok, key, value, f"finite [lo, hi] with {low} <= lo <= hi <= {high}")
    return float(value[0]), float(value[1])


def _positive(value: Any, key: str) -> float:
    require(_number(value) and value > 0, key, value, "a finite number > 0")
    return float(value)


def _box(value: Any, key: str) -> np.ndarray:
    ok = value is not None and len(value) == 3 and all(v > 0 for v in value)
    require(ok, key, value, "three positive half extents [x, y, z] in m")
    return np.asarray(value, dtype=float)


@dataclass(frozen=True)
class Randomization:
    noise_scale: float
    obs_std: np.ndarray | None  # (109,) before s_c, or None when off
    action_std: float | None
    gravity: tuple[float, float] | None
    torque_scale: tuple[float, float] | None
    link_mass: tuple[float, float] | None
    link_size: tuple[float, float] | None
    actuator_damping: bool
    control_dt: tuple[float, float] | None

    @classmethod
    def from_config(cls, cfg: Mapping) -> Randomization:
        s_c = cfg.get("noise_scale", 0.0)
        require(
            _number(s_c) and 0 <= s_c <= 1,
            "randomization.noise_scale",
            s_c,
            "s_c in [0, 1]",
        )

        def on(name: str) -> bool:
            return bool(cfg.get(name, {}).get("enabled", False))

        def ranged(name: str, low: float = 1e-3, high: float = np.inf):
            """The term's checked (low, high) range where it is enabled, else None."""
            return _range(cfg[name], f"randomization.{name}.range", low, high) if on(name) else None

        obs_std = None
        if on("observation_noise"):
            std = cfg["observation_noise"]["std"]
            parts = []
            for block, size in OBS_BLOCKS:
                v = std.get(block)
                require(
                    _number(v) and v >= 0,
                    f"randomization.observation_noise.std.{block}",
                    v,
                    "a finite std >= 0",
                )
                parts.append(np.full(size, float(v)))
            obs_std = np.concatenate(parts)
        action_std = None
        if on("action_noise"):
            action_std = cfg["action_noise"].get("std")
            require(
                _number(action_std) and action_std >= 0,
                "randomization.action_noise.std",
                action_std,
                "a finite std >= 0 (rad)",
            )
        return cls(
            noise_scale=float(s_c),
            obs_std=obs_std,
            action_std=None if action_std is None else float(action_std),
            gravity=ranged("gravity"),
            torque_scale=ranged("torque_scale"),
            link_mass=ranged("link_mass"),
            link_size=ranged("link_size"),
            actuator_damping=on("actuator_damping"),
            control_dt=ranged("control_dt", 1e-5, 0.1),
        )


@dataclass(frozen=True)
class Limits:
    """One degree's limits, as plain numbers (read on every step, so no config lookups)."""

    joint_speed: float
    joint_acceleration: float
    foot_region: np.ndarray  # (3,) half extents


@dataclass(frozen=True)
class Constraints:
    rho_enabled: bool
    rho: Limits
    rho_coefs: np.ndarray  # (4,) in RHO_NAMES order
    foot_clearance_height: float
    kappa: Limits
    zmp_support_margin: float
    recovery_enabled: bool
    recovery: np.ndarray  # (5,) bonus per kappa term
    eta_enabled: bool
    eta: Limits
    eta_zmp_distance: float
    eta_min_contacts: int
    eta_grace_steps: int

    @classmethod
    def from_config(cls, cfg: Mapping) -> Constraints:
        for deg, names in (("rho", RHO_NAMES), ("kappa", KAPPA_NAMES), ("eta", KAPPA_NAMES)):
            for name in names:
                require(
                    name in cfg[deg], f"constraints.{deg}", sorted(cfg[deg]), f"a '{name}' entry"
                )

        def limits(deg: str) -> Limits:
            c = cfg[deg]
            return Limits(
                joint_speed=_positive(
                    c["joint_speed"]["limit"], f"constraints.{deg}.joint_speed.limit"
                ),
                joint_acceleration=_positive(
                    c["joint_acceleration"]["limit"], f"constraints.{deg}.joint_acceleration.limit"
                ),
                foot_region=_box(
                    c["foot_region"]["half_extents"], f"constraints.{deg}.foot_region.half_extents"
                ),
            )

        margin = cfg["kappa"]["zmp"]["support_margin"]
        require(margin >= 0, "constraints.kappa.zmp.support_margin", margin, ">= 0 m")
        min_contacts = cfg["eta"]["foot_contacts"]["min_contacts"]
        require(
            min_contacts in (0, 1, 2, 3, 4),
            "constraints.eta.foot_contacts.min_contacts",
            min_contacts,
            "an integer 0..4",
        )
        grace = cfg["eta"].get("grace_steps", 0)
        require(
            isinstance(grace, int) and grace >= 0,
            "constraints.eta.grace_steps",
            grace,
            "an integer >= 0",
        )
        return cls(
            rho_enabled=bool(cfg["rho"]["enabled"]),
            rho=limits("rho"),
            rho_coefs=np.array([float(cfg["rho"][n]["coef"]) for n in RHO_NAMES]),
            foot_clearance_height=float(cfg["rho"]["foot_clearance"]["desired_height"]),
            kappa=limits("kappa"),
            zmp_support_margin=float(margin),
            recovery_enabled=bool(cfg["recovery"]["enabled"]),
            recovery=np.array([float(cfg["recovery"][n]) for n in KAPPA_NAMES]),
            eta_enabled=bool(cfg["eta"]["enabled"]),
            eta=limits("eta"),
            eta_zmp_distance=_positive(
                cfg["eta"]["zmp"]["max_distance"], "constraints.eta.zmp.max_distance"
            ),
            eta_min_contacts=int(min_contacts),
            eta_grace_steps=int(grace),
        )


@dataclass(frozen=True)
class EnvConfig:
    """Everything the environment needs, validated."""

    robot: RobotDescription
    backend: str
    control_dt: float
    substeps: int
    gravity: float
    foot_friction: float
    ground_friction: float
    contact_threshold: float
    actuator: dict  # the actuator group (type pd, sea or net and its parameters)
    kp: float  # position gain of the actuator; model-based controllers use it too
    kd: float
    torque_limit: float
    randomization: Randomization
    constraints: Constraints
    reward_coefs: np.ndarray  # (7,)
    reward_curriculum: np.ndarray  # (7,) bool
    kernel_scales: tuple[float, float]  # c of K(c e) for the linear and angular velocity terms
    curriculum_scale: float
    max_episode_steps: int
    resample_steps: int | None  # a new command every this many steps within an episode
    command_low: np.ndarray
    command_high: np.ndarray
    command_one_axis: bool  # task.command_axes = one: each command moves along one axis only
    initial_joint_noise: float
    fall_min_height: float
    fall_max_tilt: float

    @classmethod
    def from_config(cls, cfg: Mapping) -> EnvConfig:
        sim, act, task, rew = cfg["sim"], cfg["actuator"], cfg["task"], cfg["reward"]
        require(
            sim.get("backend") in BACKENDS,
            "sim.backend",
            sim.get("backend"),
            f"one of {list(BACKENDS)}",
        )
        check_actuator(act)
        substeps = sim["substeps"]
        require(
            isinstance(substeps, int) and substeps >= 1, "sim.substeps", substeps, "an integer >= 1"
        )
        steps = task["max_episode_steps"]
        require(
            isinstance(steps, int) and steps >= 1,
            "task.max_episode_steps",
            steps,
            "an integer >= 1",
        )
        low, high = [], []
        for axis in ("forward", "lateral", "yaw_rate"):
            r = task["command"][axis]
            ok = len(r) == 2 and all(_number(v) for v in r) and r[0] <= r[1]
            require(ok, f"task.command.{axis}", r, "finite [lo, hi], lo <= hi")
            low.append(float(r[0]))
            high.append(float(r[1]))
        axes = task.get("command_axes", "all")
        require(axes in ("all", "one"), "task.command_axes", axes, "all or one")
        require(
            axes == "all" or all(lo <= 0.0 <= hi for lo, hi in zip(low, high, strict=True)),
            "task.command",
            dict(task["command"]),
            "ranges that hold 0 with command_axes=one (the other axes are held at 0)",
        )
        terms = rew["terms"]
        for name in REWARD_NAMES:
            require(name in terms, "reward.terms", sorted(terms), f"a '{name}' entry")
        k_c = rew["curriculum_scale"]
        require(
            _number(k_c) and 0 <= k_c <= 1,
            "reward.curriculum_scale",
            k_c,
            "k_c in [0, 1]",
        )
        resample = task.get("resample_s")
        require(
            resample is None or (_number(resample) and resample > 0),
            "task.resample_s",
            resample,
            "null (one command per episode) or a duration > 0 s",
        )
        noise = task["initial_joint_noise"]
        require(_number(noise) and noise >= 0, "task.initial_joint_noise", noise, ">= 0 rad")
        return cls(
            robot=RobotDescription.from_config(cfg["robot"]),
            backend=str(sim["backend"]),
            control_dt=_positive(sim["control_dt"], "sim.control_dt"),
            substeps=substeps,
            gravity=_positive(sim["gravity"], "sim.gravity"),
            foot_friction=_positive(sim["foot_friction"], "sim.foot_friction"),
            ground_friction=_positive(sim["ground_friction"], "sim.ground_friction"),
            contact_threshold=float(sim["contact_threshold"]),
            actuator=dict(act),
            kp=_positive(act["kp"], "actuator.kp"),
            kd=float(act["kd"]),
            torque_limit=_positive(act["torque_limit"], "actuator.torque_limit"),
            randomization=Randomization.from_config(cfg["randomization"]),
            constraints=Constraints.from_config(cfg["constraints"]),
            reward_coefs=np.array([float(terms[n]["coef"]) for n in REWARD_NAMES]),
            reward_curriculum=np.array([bool(terms[n]["curriculum"]) for n in REWARD_NAMES]),
            kernel_scales=tuple(
                _positive(terms[n].get("kernel_scale", 1.0), f"reward.terms.{n}.kernel_scale")
                for n in ("linear_velocity", "angular_velocity")
            ),
            curriculum_scale=float(k_c),
            max_episode_steps=steps,
            resample_steps=None
            if resample is None
            else max(1, int(round(resample / _positive(sim["control_dt"], "sim.control_dt")))),
            command_low=np.array(low),
            command_high=np.array(high),
            command_one_axis=axes == "one",
            initial_joint_noise=float(noise),
            fall_min_height=float(task["fall"]["min_base_height"]),
            fall_max_tilt=_positive(task["fall"]["max_tilt"], "task.fall.max_tilt"),
        )
