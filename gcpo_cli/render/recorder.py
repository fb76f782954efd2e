"""Agents stepped in lockstep in one or more simulators, a camera following each robot.

One environment per simulator (in this process: the camera needs the engine), one instance per
agent in it; every ``steps_per_frame`` control steps each instance is photographed, labelled
with its command, its measured twist (averaged over the frame's steps, since the gait makes it
swing within a step cycle) and the κ constraints it broke in those steps, and the panels are
tiled (a row per simulator, a column per agent) into one frame.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from gcpo_cli.env.layout import obs_slices
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES
from gcpo_cli.errors import GcpoError
from gcpo_cli.render.overlay import GREY, RED, WHITE, Line, annotate
from gcpo_cli.render.video import tile
from gcpo_cli.sim.base import View

_CMD = obs_slices()["command"]
_FALL = ETA_NAMES.index("fall")
SHORT = {
    "joint_speed": "joint speed",
    "joint_acceleration": "joint acc",
    "foot_region": "foot region",
    "zmp": "ZMP",
    "foot_contacts": "contacts",
}
FELL_SHOWN_S = 1.0  # how long a panel says it fell (and respawned)


def require_offscreen_gl() -> None:
    """MuJoCo's renderer needs an offscreen OpenGL; EGL unless the user chose one. Checked by
    making a renderer for a one-geom model (gcpo render, before anything is written; its
    benchmark)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string(
            "<mujoco><worldbody><geom size='1'/></worldbody></mujoco>"
        )
        mujoco.Renderer(model, 8, 8).close()
    except Exception as exc:  # the GL libraries raise their own types
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise GcpoError(
            f"render.sims: mujoco needs an offscreen OpenGL and MUJOCO_GL="
            f"{os.environ['MUJOCO_GL']} did not work here ({first}); expected MUJOCO_GL=egl or "
            "osmesa with its library installed, or render.sims=[pybullet]"
        ) from None


@dataclass(frozen=True)
class Camera:
    """The view of every panel, following its robot's base in x and y at a fixed height."""

    distance: float
    azimuth_deg: float
    elevation_deg: float
    fov_deg: float
    target_height: float
    width: int
    height: int

    def view(self, base_xy: np.ndarray) -> View:
        target = (float(base_xy[0]), float(base_xy[1]), self.target_height)
        return View(
            target,
            self.distance,
            self.azimuth_deg,
            self.elevation_deg,
            self.fov_deg,
            self.width,
            self.height,
        )


@dataclass
class Row:
    """One simulator's environment and the agents of its instances, in column order."""

    sim: str
    env: object  # a BatchedANYmalEnv: its ``sim`` renders
    agents: list  # reset(ids), act(obs (1, 109)) -> (1, 12)
    names: list[str]
    falls: np.ndarray = field(init=False)
    broken: np.ndarray = field(init=False)  # steps with each κ term broken, per instance

    def __post_init__(self) -> None:
        self.falls = np.zeros(len(self.agents), dtype=int)
        self.broken = np.zeros((len(self.agents), len(KAPPA_NAMES)), dtype=int)


@dataclass
class Timing:
    steps: int = 0
    frames: int = 0
    step_s: float = 0.0  # agents and simulation
    render_s: float = 0.0  # camera images
    overlay_s: float = 0.0  # text and tiling


def record(
    rows: list[Row],
    segments: list[tuple[np.ndarray, int]],
    camera: Camera,
    steps_per_frame: int,
    dt: float,
    seed: int,
    overlay: bool,
    on_frame: Callable[[np.ndarray], None],
    advance: Callable[[int], None] = lambda n: None,
) -> Timing:
    """Run ``segments`` ((command (3,), control steps) in order) and hand each tiled frame to
    ``on_frame``; falls respawn (as in ``gcpo evaluate``) and are counted per instance."""
    timing = Timing()
    obs = {}
    since_fall = {r.sim: np.full(len(r.agents), 1 << 30) for r in rows}
    twist_sum = {r.sim: np.zeros((len(r.agents), 3)) for r in rows}
    broke = {r.sim: np.zeros((len(r.agents), len(KAPPA_NAMES)), dtype=bool) for r in rows}
    t_global = 0
    for command, steps in segments:
        commands = {r.sim: np.tile(command, (len(r.agents), 1)) for r in rows}
        for r in rows:
            if r.sim not in obs:
                obs[r.sim], _ = r.env.reset(seed=seed, options={"command": commands[r.sim]})
            else:
                r.env.set_command(commands[r.sim])
                obs[r.sim][:, _CMD] = command
        for _ in range(steps):
            tick = time.perf_counter()
            for r in rows:
                o = obs[r.sim]
                action = np.concatenate([a.act(o[i : i + 1]) for i, a in enumerate(r.agents)])
                o, _, terminated, truncated, info = r.env.step(action)
                twist_sum[r.sim] += info["base_twist"]
                broke[r.sim] |= info["costs"] > 0
                r.broken += info["costs"] > 0
                fell = terminated & info["eta"][:, _FALL]
                r.falls += fell
                since_fall[r.sim] = np.where(fell, 0, since_fall[r.sim] + 1)
                done = np.flatnonzero(terminated | truncated)
                for i in done:
                    r.agents[i].reset(np.array([0]))
                if len(done):
                    r.env.set_command(commands[r.sim])
                    o[done, _CMD] = command
                obs[r.sim] = o
            t_global += 1
            timing.steps += 1
            timing.step_s += time.perf_counter() - tick
            advance(1)
            if t_global % steps_per_frame:
                continue
            grid = []
            for r in rows:
                tick = time.perf_counter()
                base = r.env.state.base_pos
                images = [
                    r.env.sim.camera_image(i, camera.view(base[i])) for i in range(len(r.agents))
                ]
                timing.render_s += time.perf_counter() - tick
                tick = time.perf_counter()
                if overlay:
                    mean = twist_sum[r.sim] / steps_per_frame
                    images = [
                        annotate(
                            image,
                            _lines(
                                f"{r.names[i]} | {r.sim}",
                                t_global * dt,
                                command,
                                mean[i],
                                broke[r.sim][i],
                                since_fall[r.sim][i] * dt < FELL_SHOWN_S,
                            ),
                        )
                        for i, image in enumerate(images)
                    ]
                grid.append(images)
                twist_sum[r.sim][:] = 0.0
                broke[r.sim][:] = False
                timing.overlay_s += time.perf_counter() - tick
            tick = time.perf_counter()
            on_frame(tile(grid))
            timing.overlay_s += time.perf_counter() - tick
            timing.frames += 1
    return timing


def _lines(
    label: str, t: float, command: np.ndarray, measured: np.ndarray, broke: np.ndarray, fell: bool
) -> list[Line]:
    def twist(v: np.ndarray) -> str:
        return f"vx {v[0]:+.2f}  vy {v[1]:+.2f}  wz {v[2]:+.2f}"

    lines: list[Line] = [
        (f"{label}   t {t:4.1f} s", WHITE),
        (f"cmd   {twist(command)}", GREY),
        (f"meas  {twist(measured)}", WHITE),
    ]
    names = [SHORT[n] for n, b in zip(KAPPA_NAMES, broke, strict=True) if b]
    lines.append(("kappa: " + (", ".join(names) if names else "none"), RED if names else GREY))
    if fell:
        lines.append(("FELL (respawned)", RED))
    return lines
