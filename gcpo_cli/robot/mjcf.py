"""Emit a :class:`RobotDescription` as MJCF (MuJoCo), from the same figures as the URDF.

Same bodies, masses, full inertias, joint origins, axes and limits, the same primitive collision
shapes (MuJoCo boxes take half extents, cylinders a radius and half length along ``zaxis``) and
the foot spheres as geoms of the shanks. Where the engines differ: MuJoCo combines the friction
of two touching geoms by their maximum (PyBullet multiplies), so the floor gets friction 0 and
each robot geom carries the product PyBullet would use; the robot collides with the floor only
(no self-collision, as PyBullet's URDF default); contacts use ``solref`` 5 ms, twice the
control step, MuJoCo's stiffest stable setting at that step; friction cones are elliptic with
``impratio`` 10, without which the standing feet creep outwards (measured: 12 mm in 2 s, and
the base 8 mm lower than in PyBullet; with it 0.6 mm).
"""

from __future__ import annotations

import numpy as np

from gcpo_cli.robot.description import LEG_MIRROR, RobotDescription
from gcpo_cli.robot.names import JOINT_KINDS

_AXIS = {"HAA": "1 0 0", "HFE": "0 1 0", "KFE": "0 1 0"}
LINK_FRICTION = 0.5  # PyBullet's default lateral friction of a URDF link without its own


def _v(x) -> str:
    return " ".join(f"{float(c):.9g}" for c in x)


def _inertial(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    return f'<inertial pos="{_v(com)}" mass="{mass:.9g}" fullinertia="{_v(inertia)}"/>'


def _box(size, xyz, scale: float, friction: float) -> str:
    half = np.asarray(size) * scale / 2
    return (
        f'<geom type="box" size="{_v(half)}" pos="{_v(np.asarray(xyz))}" '
        f'friction="{friction:.9g}"/>'
    )


def _cylinder(radius, length, xyz, axis, scale: float, friction: float) -> str:
    return (
        f'<geom type="cylinder" size="{radius * scale:.9g} {length * scale / 2:.9g}" '
        f'pos="{_v(xyz)}" zaxis="{_v(axis)}" friction="{friction:.9g}"/>'
    )


def to_mjcf(
    robot: RobotDescription,
    foot_friction: float,
    ground_friction: float,
    timestep: float,
    gravity: float,
) -> str:
    """The MJCF text: floor, base on a free joint, per leg hip, thigh, shank and foot geom."""
    col = robot.spec["collision"]
    lim = robot.spec["joint_limits"]
    s0 = robot.size_scale[0]
    body_mu = LINK_FRICTION * ground_friction
    base = [
        _box(col["base_box"]["size"], np.asarray(col["base_box"]["xyz"]) * s0, s0, body_mu),
        _box(col["belly_box"]["size"], np.asarray(col["belly_box"]["xyz"]) * s0, s0, body_mu),
    ]
    hip_cyl = col["base_hip_cylinder"]
    for sx, sy in LEG_MIRROR.values():
        xyz = np.asarray(hip_cyl["xyz"]) * [sx, sy, 1.0] * s0
        base.append(_cylinder(hip_cyl["radius"], hip_cyl["length"], xyz, (1, 0, 0), s0, body_mu))
    legs = []
    for leg in robot.legs:
        sx, sy = LEG_MIRROR[leg.name]
        idx = {k: robot.link_index(leg.name, k) for k in ("hip", "thigh", "shank")}
        sc = {k: robot.size_scale[i] for k, i in idx.items()}
        hc, tb, shank = col["hip_cylinder"], col["thigh_box"], col["shank_cylinder"]
        shapes = {
            "hip": _cylinder(
                hc["radius"],
                hc["length"],
                np.asarray(hc["xyz"]) * [sx, sy, 1.0] * sc["hip"],
                (0, 1, 0),
                sc["hip"],
                body_mu,
            ),
            "thigh": _box(
                tb["size"],
                np.asarray(tb["xyz"]) * [sx, sy, 1.0] * sc["thigh"],
                sc["thigh"],
                body_mu,
            ),
            "shank": _cylinder(
                shank["radius"],
                shank["length"],
                leg.foot_in_shank / 2,
                leg.foot_in_shank,
                sc["shank"],
                body_mu,
            )
            + f'<geom name="{leg.name}_FOOT" type="sphere" size="{robot.foot_radius:.9g}" '
            f'pos="{_v(leg.foot_in_shank)}" friction="{foot_friction * ground_friction:.9g}"/>',
        }
        origins = {"HAA": leg.haa_origin, "HFE": leg.hfe_origin, "KFE": leg.kfe_origin}
        opened = []
        for kind, link_kind in zip(JOINT_KINDS, ("hip", "thigh", "shank"), strict=True):
            i = idx[link_kind]
            opened.append(
                f'<body name="{leg.name}_{link_kind}" pos="{_v(origins[kind])}">'
                f'<joint name="{leg.name}_{kind}" axis="{_AXIS[kind]}" '
                f'range="{-lim["position"]} {lim["position"]}"/>'
                f"{_inertial(robot.mass(i), robot.com(i), robot.inertia(i))}{shapes[link_kind]}"
            )
        legs.append("".join(opened) + "</body>" * 3)
    motors = "".join(f'<motor joint="{leg.name}_{k}"/>' for leg in robot.legs for k in JOINT_KINDS)
    return (
        f'<mujoco model="{robot.spec["name"]}">'
        '<compiler angle="radian" autolimits="true" inertiafromgeom="false"/>'
        f'<option timestep="{timestep:.9g}" gravity="0 0 {-gravity:.9g}" '
        'cone="elliptic" impratio="10"/>'
        '<default><geom contype="1" conaffinity="0" condim="3" solref="0.005 1"/></default>'
        # for gcpo render only (no effect on the dynamics): a lit sky and a checkered floor,
        # so that a camera following the base shows the robot moving
        '<visual><headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5"/></visual>'
        '<asset><texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0.85 0.9 1" '
        'width="16" height="256"/>'
        '<texture name="grid" type="2d" builtin="checker" width="256" height="256" '
        'rgb1="0.95 0.95 0.95" rgb2="0.6 0.7 0.95"/>'
        '<material name="grid" texture="grid" texrepeat="1 1" texuniform="true"/></asset>'
        "<worldbody>"
        '<light pos="0 0 5" dir="0 0 -1" directional="true" castshadow="false"/>'
        '<geom name="floor" type="plane" size="0 0 1" contype="0" conaffinity="1" friction="0" '
        'material="grid"/>'
        f'<body name="base" pos="0 0 {robot.nominal_base_height:.9g}"><freejoint name="root"/>'
        f"{_inertial(robot.mass(0), robot.com(0), robot.inertia(0))}{''.join(base)}"
        f"{''.join(legs)}</body></worldbody><actuator>{motors}</actuator></mujoco>"
    )
