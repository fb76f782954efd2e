"""ANYmal as data: one parametric description that every simulator backend emits from.

The published figures are for the LF leg; the other legs are mirrored (y for the right legs,
x for the hind legs). Per-link mass and size scale factors rebuild the robot for the paper's
link randomisation: mass scales the link's mass and inertia, size scales its geometry, the
origin of the joint it carries, its centre of mass and (through mass x length^2) its inertia.
"""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from gcpo_cli.errors import require
from gcpo_cli.robot.kinematics import Geometry, legs
from gcpo_cli.robot.names import LEG_NAMES, LINK_KINDS, N_LINKS

# (x sign, y sign) that mirror the LF figures onto each leg.
LEG_MIRROR = {"LF": (1.0, 1.0), "RF": (1.0, -1.0), "LH": (-1.0, 1.0), "RH": (-1.0, -1.0)}


def _mirror(xyz: Sequence[float], leg: str) -> np.ndarray:
    sx, sy = LEG_MIRROR[leg]
    return np.array([sx * xyz[0], sy * xyz[1], xyz[2]], dtype=float)


def _mirror_inertia(inertia: Sequence[float], leg: str) -> np.ndarray:
    """Mirror (ixx, iyy, izz, ixy, ixz, iyz): a reflection flips the products it touches."""
    sx, sy = LEG_MIRROR[leg]
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([ixx, iyy, izz, sx * sy * ixy, sx * ixz, sy * iyz], dtype=float)


def _scale_vector(value: float | Sequence[float], key: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (N_LINKS,)).copy()
    require(bool(np.all(arr > 0)), key, value, f"positive scale factors (one, or {N_LINKS})")
    return arr


@dataclass(frozen=True)
class Leg:
    """One leg's geometry in its parent frames, mirrored and scaled."""

    name: str
    haa_origin: np.ndarray  # in the base frame
    hfe_origin: np.ndarray  # in the hip frame
    kfe_origin: np.ndarray  # in the thigh frame
    foot_in_shank: np.ndarray  # foot centre in the shank (KFE) frame
    adapter_in_shank: np.ndarray


# m/s^2: the g that the trot's stance forces and the drives' gravity feed-forward are tuned for
# (sim.gravity's default). Not sim.gravity itself: evaluate's gravity scenario changes that and,
# as the paper's test has it, retunes neither.
TUNED_GRAVITY = 9.81


@dataclass(frozen=True)
class RobotDescription:
    """The robot the simulators build. ``spec`` holds the LF figures from ``conf/robot``."""

    spec: Mapping
    mass_scale: np.ndarray = field(default_factory=lambda: np.ones(N_LINKS))
    size_scale: np.ndarray = field(default_factory=lambda: np.ones(N_LINKS))

    @classmethod
    def from_config(cls, robot_cfg: Mapping) -> RobotDescription:
        spec = json.loads(json.dumps(dict(robot_cfg), default=list))
        for kind in ("base", *LINK_KINDS):
            require(spec[kind]["mass"] > 0, f"robot.{kind}.mass", spec[kind]["mass"], "> 0 kg")
        require(spec["foot_radius"] > 0, "robot.foot_radius", spec["foot_radius"], "> 0 m")
        return cls(
            spec=spec,
            mass_scale=_scale_vector(spec.get("link_mass_scale", 1.0), "robot.link_mass_scale"),
            size_scale=_scale_vector(spec.get("link_size_scale", 1.0), "robot.link_size_scale"),
        )

    def scaled(self, mass_scale: np.ndarray, size_scale: np.ndarray) -> RobotDescription:
        """The same robot with per-link factors multiplied in (used by link randomisation)."""
        return RobotDescription(
            self.spec,
            self.mass_scale * _scale_vector(mass_scale, "randomization.link_mass"),
            self.size_scale * _scale_vector(size_scale, "randomization.link_size"),
        )

    # -- per-link inertial data, index order of LINK_NAMES -------------------------------------
    def link_index(self, leg: str, kind: str) -> int:
        return 1 + LEG_NAMES.index(leg) * 3 + LINK_KINDS.index(kind)

    def mass(self, i: int) -> float:
        kind = "base" if i == 0 else LINK_KINDS[(i - 1) % 3]
        return float(self.spec[kind]["mass"] * self.mass_scale[i])

    def com(self, i: int) -> np.ndarray:
        if i == 0:
            return np.asarray(self.spec["base"]["com"], dtype=float) * self.size_scale[0]
        leg, kind = LEG_NAMES[(i - 1) // 3], LINK_KINDS[(i - 1) % 3]
        return _mirror(self.spec[kind]["com"], leg) * self.size_scale[i]

    def inertia(self, i: int) -> np.ndarray:
        factor = self.mass_scale[i] * self.size_scale[i] ** 2
        if i == 0:
            return np.asarray(self.spec["base"]["inertia"], dtype=float) * factor
        leg, kind = LEG_NAMES[(i - 1) // 3], LINK_KINDS[(i - 1) % 3]
        return _mirror_inertia(self.spec[kind]["inertia"], leg) * factor

    @property
    def total_mass(self) -> float:
        return sum(self.mass(i) for i in range(N_LINKS))

    # -- kinematics ----------------------------------------------------------------------------
    def leg(self, name: str) -> Leg:
        kin = self.spec["kinematics"]
        s = {kind: self.size_scale[self.link_index(name, kind)] for kind in LINK_KINDS}
        adapter = _mirror(kin["foot_adapter"], name) * s["shank"]
        return Leg(
            name=name,
            haa_origin=_mirror(kin["haa_origin"], name) * self.size_scale[0],
            hfe_origin=_mirror(kin["hfe_origin"], name) * s["hip"],
            kfe_origin=_mirror(kin["kfe_origin"], name) * s["thigh"],
            foot_in_shank=adapter + _mirror(kin["foot_offset"], name) * s["shank"],
            adapter_in_shank=adapter,
        )

    @functools.cached_property
    def legs(self) -> tuple[Leg, ...]:
        """Built once per description (the trot's IK reads them three times a control step);
        read-only arrays, so that no caller can change the robot through them."""
        built = tuple(self.leg(name) for name in LEG_NAMES)
        for leg in built:
            for value in vars(leg).values():
                if isinstance(value, np.ndarray):
                    value.setflags(write=False)
        return built

    @property
    def foot_radius(self) -> float:
        return float(self.spec["foot_radius"] * np.mean(self.size_scale[3::3]))

    @property
    def nominal_q(self) -> np.ndarray:
        """Nominal standing joint positions, joint order LF, RF, LH, RH x HAA, HFE, KFE."""
        haa, hfe, kfe = self.spec["nominal_front"]
        front, hind = [haa, hfe, kfe], [haa, -hfe, -kfe]
        return np.array(front + front + hind + hind, dtype=float)

    def foot_positions(self, q: np.ndarray) -> np.ndarray:
        """Forward kinematics: feet in the base frame, (..., 4, 3) for q of shape (..., 12)."""
        q = np.asarray(q, dtype=float)
        flat = q.reshape(-1, 12)
        geometry = Geometry.of([self]).subset(np.zeros(len(flat), dtype=int))
        return legs(geometry, flat).feet.reshape(*q.shape[:-1], 4, 3)

    @property
    def nominal_feet(self) -> np.ndarray:
        """Feet in the base frame at the nominal pose (the f_i^0 of the paper's region terms)."""
        return self.foot_positions(self.nominal_q)

    @property
    def nominal_base_height(self) -> float:
        """Base height with the nominal pose and the feet just touching flat ground."""
        return float(-self.nominal_feet[:, 2].mean() + self.foot_radius)

    @functools.cached_property
    def _digest(self) -> str:
        payload = json.dumps(
            {"spec": self.spec, "mass": self.mass_scale.tolist(), "size": self.size_scale.tolist()},
            sort_keys=True,
        )
        return hashlib.sha256(payload.encode()).hexdigest()[:16]

    def digest(self) -> str:
        """Short hash of everything that defines the robot, for dataset and checkpoint checks.

        Computed once per description: the environment compares digests at every reset."""
        return self._digest
