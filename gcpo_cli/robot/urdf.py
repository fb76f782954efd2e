"""Emit a :class:`RobotDescription` as URDF (PyBullet). Primitive collision shapes only."""

from __future__ import annotations

import math

import numpy as np

from gcpo_cli.robot.description import LEG_MIRROR, RobotDescription
from gcpo_cli.robot.names import JOINT_KINDS

_AXIS = {"HAA": "1 0 0", "HFE": "0 1 0", "KFE": "0 1 0"}
_CYL_ALONG_X = (0.0, math.pi / 2, 0.0)
_CYL_ALONG_Y = (math.pi / 2, 0.0, 0.0)


def _v(x) -> str:
    return " ".join(f"{float(c):.9g}" for c in x)


def _inertial(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    ixx, iyy, izz, ixy, ixz, iyz = (float(c) for c in inertia)
    return (
        f'<inertial><origin xyz="{_v(com)}" rpy="0 0 0"/><mass value="{mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" iyy="{iyy:.9g}" izz="{izz:.9g}" ixy="{ixy:.9g}" '
        f'ixz="{ixz:.9g}" iyz="{iyz:.9g}"/></inertial>'
    )


def _collision(geometry: str, xyz, rpy=(0.0, 0.0, 0.0)) -> str:
    return (
        f'<collision><origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'
        f"<geometry>{geometry}</geometry></collision>"
    )


def _box(size, scale: float) -> str:
    return f'<box size="{_v(np.asarray(size) * scale)}"/>'


def _cylinder(radius: float, length: float, scale: float) -> str:
    return f'<cylinder radius="{radius * scale:.9g}" length="{length * scale:.9g}"/>'


def _along(direction: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy that turns a cylinder's z axis onto ``direction``."""
    d = direction / np.linalg.norm(direction)
    return (-math.asin(d[1]), math.atan2(d[0], d[2]), 0.0)


def to_urdf(robot: RobotDescription) -> str:
    """The URDF text: base, then per leg hip, thigh, shank and a massless fixed foot link."""
    col = robot.spec["collision"]
    lim = robot.spec["joint_limits"]
    s0 = robot.size_scale[0]
    base_shapes = [
        _collision(_box(col["base_box"]["size"], s0), np.asarray(col["base_box"]["xyz"]) * s0),
        _collision(_box(col["belly_box"]["size"], s0), np.asarray(col["belly_box"]["xyz"]) * s0),
    ]
    hip_cyl = col["base_hip_cylinder"]
    for sx, sy in LEG_MIRROR.values():
        xyz = np.asarray(hip_cyl["xyz"]) * [sx, sy, 1.0] * s0
        shape = _cylinder(hip_cyl["radius"], hip_cyl["length"], s0)
        base_shapes.append(_collision(shape, xyz, _CYL_ALONG_X))
    parts = [
        f'<?xml version="1.0"?><robot name="{robot.spec["name"]}">',
        f'<link name="base">{_inertial(robot.mass(0), robot.com(0), robot.inertia(0))}'
        + "".join(base_shapes)
        + "</link>",
    ]
    for leg in robot.legs:
        sx, sy = LEG_MIRROR[leg.name]
        idx = {k: robot.link_index(leg.name, k) for k in ("hip", "thigh", "shank")}
        sc = {k: robot.size_scale[i] for k, i in idx.items()}
        hip_xyz = np.asarray(col["hip_cylinder"]["xyz"]) * [sx, sy, 1.0] * sc["hip"]
        thigh_xyz = np.asarray(col["thigh_box"]["xyz"]) * [sx, sy, 1.0] * sc["thigh"]
        shank = col["shank_cylinder"]
        link_shapes = {
            "hip": _collision(
                _cylinder(col["hip_cylinder"]["radius"], col["hip_cylinder"]["length"], sc["hip"]),
                hip_xyz,
                _CYL_ALONG_Y,
            ),
            "thigh": _collision(_box(col["thigh_box"]["size"], sc["thigh"]), thigh_xyz),
            "shank": _collision(
                _cylinder(shank["radius"], shank["length"], sc["shank"]),
                leg.foot_in_shank / 2,
                _along(leg.foot_in_shank),
            ),
        }
        origins = {"HAA": leg.haa_origin, "HFE": leg.hfe_origin, "KFE": leg.kfe_origin}
        parents = {"HAA": "base", "HFE": f"{leg.name}_hip", "KFE": f"{leg.name}_thigh"}
        for kind, link_kind in zip(JOINT_KINDS, ("hip", "thigh", "shank"), strict=True):
            link = f"{leg.name}_{link_kind}"
            i = idx[link_kind]
            parts.append(
                f'<link name="{link}">{_inertial(robot.mass(i), robot.com(i), robot.inertia(i))}'
                f"{link_shapes[link_kind]}</link>"
                f'<joint name="{leg.name}_{kind}" type="revolute">'
                f'<parent link="{parents[kind]}"/><child link="{link}"/>'
                f'<origin xyz="{_v(origins[kind])}" rpy="0 0 0"/><axis xyz="{_AXIS[kind]}"/>'
                f'<limit lower="{-lim["position"]}" upper="{lim["position"]}" '
                f'effort="{lim["effort"]}" velocity="{lim["velocity"]}"/>'
                f'<dynamics damping="0" friction="0"/></joint>'
            )
        foot_sphere = _collision(f'<sphere radius="{robot.foot_radius:.9g}"/>', (0, 0, 0))
        parts.append(
            f'<link name="{leg.name}_FOOT">'
            f'<inertial><origin xyz="0 0 0"/><mass value="0"/>'
            f'<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
            f"{foot_sphere}</link>"
            f'<joint name="{leg.name}_FOOT_FIXED" type="fixed">'
            f'<parent link="{leg.name}_shank"/><child link="{leg.name}_FOOT"/>'
            f'<origin xyz="{_v(leg.foot_in_shank)}" rpy="0 0 0"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)
