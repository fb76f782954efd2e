"""``gcpo render``: an MP4 and a GIF of agents walking, headless, on this machine's CPU.

A stage of its own rather than an ``evaluate`` option: evaluate runs many instances in worker
processes and writes tables; a video needs the engines in this process (the camera), a few
instances in lockstep and one schedule of commands. Agents are the checkpoint's policy and any
conf/controller option (a column each); simulators are rows. Writes ``video.mp4`` (every frame,
real time), ``video.gif`` (``render.gif``: smaller, for a README), ``summary.json`` (frames,
falls and κ violations per panel, and where the time went) and the resolved config.
"""

from __future__ import annotations

import sys

import numpy as np
from omegaconf import DictConfig, OmegaConf
from rich.progress import Progress

from gcpo_cli.control.trot import TrotParams
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.settings import BACKENDS, KAPPA_NAMES, EnvConfig
from gcpo_cli.errors import require
from gcpo_cli.evaluate.agents import PolicyAgent, TrotAgent, policy_checkpoint, trained_network
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import config_dir, group_option
from gcpo_cli.render import recorder, video
from gcpo_cli.runs import run_dir, save_config, seed_everything, write_json

POLICY = "policy"
NO_POLICY = "render.agents without policy, e.g. [trot_omni]"


def _controllers() -> list[str]:
    return sorted(p.stem for p in (config_dir() / "controller").glob("*.yaml") if p.stem != POLICY)


def _names(value) -> list:
    """A list key given one name (``render.agents=trot``) means that name alone."""
    return [value] if isinstance(value, str) else list(value or [])


def _agents(cfg: DictConfig) -> list[str]:
    agents = _names(cfg.render.agents)
    allowed = [POLICY, *_controllers()]
    require(len(agents) > 0, "render.agents", agents, f"a non-empty list of {allowed}")
    for name in agents:
        require(name in allowed, "render.agents", name, f"one of {allowed}")
    return [str(a) for a in agents]


def _sims(cfg: DictConfig) -> list[str]:
    sims = [str(cfg.sim.backend)] if cfg.render.sims is None else _names(cfg.render.sims)
    require(len(sims) > 0, "render.sims", sims, f"null or a non-empty list of {list(BACKENDS)}")
    for name in sims:
        require(name in BACKENDS, "render.sims", name, f"one of {list(BACKENDS)}")
    require(len(set(sims)) == len(sims), "render.sims", sims, "each simulator once")
    return [str(s) for s in sims]


def _sim_config(cfg: DictConfig, name: str) -> dict:
    """The ``sim`` section of a row: the composed one (with its overrides) for its own engine."""
    if name == cfg.sim.backend:
        return OmegaConf.to_container(cfg.sim, resolve=True)
    return OmegaConf.to_container(group_option("sim", name), resolve=True)


def _segments(cfg: DictConfig, dt: float) -> list[tuple[np.ndarray, int]]:
    rows = OmegaConf.to_container(cfg.render.commands, resolve=True)
    expected = "a non-empty list of [forward m/s, lateral m/s, yaw rad/s, seconds > 0]"
    require(isinstance(rows, list) and len(rows) > 0, "render.commands", rows, expected)
    scale = cfg.render.duration_scale
    require(
        isinstance(scale, int | float) and scale > 0, "render.duration_scale", scale, "a factor > 0"
    )
    segments = []
    for row in rows:
        ok = isinstance(row, list) and len(row) == 4
        ok = ok and all(isinstance(x, int | float) for x in row) and row[3] > 0
        require(ok, "render.commands", row, expected)
        steps = max(1, int(round(row[3] * scale / dt)))
        segments.append((np.array(row[:3], dtype=float), steps))
    return segments


def _steps_per_frame(cfg: DictConfig, dt: float) -> int:
    fps = cfg.render.fps
    k = 0.0 if not isinstance(fps, int | float) or fps <= 0 else 1.0 / (fps * dt)
    rate = 1.0 / dt
    require(
        k >= 1 and abs(k - round(k)) < 1e-6,
        "render.fps",
        fps,
        f"the control rate {rate:g} Hz divided by an integer (e.g. {rate / 16:g} or {rate / 8:g})",
    )
    return int(round(k))


def _check_sizes(r: DictConfig) -> None:
    for key in ("width", "height"):
        v = r[key]
        ok = isinstance(v, int) and v >= 64 and v % 2 == 0
        require(ok, f"render.{key}", v, "an even number of pixels >= 64")
    g = r.gif
    ok = g.width is None or (isinstance(g.width, int) and g.width >= 32 and g.width % 2 == 0)
    require(ok, "render.gif.width", g.width, "null (no GIF) or an even number of pixels >= 32")
    ok = isinstance(g.every, int) and g.every >= 1
    require(ok, "render.gif.every", g.every, "an integer >= 1")
    for key in ("distance", "fov_deg"):
        v = r.camera[key]
        require(isinstance(v, int | float) and v > 0, f"render.camera.{key}", v, "> 0")


def _trot(name: str) -> TrotParams:
    """A conf/controller option's parameters, as `gcpo gen-reference controller=<name>` has."""
    return TrotParams.from_config(group_option("controller", name, stage="gen_reference"))


def validate(cfg: DictConfig) -> None:
    video.require_packages()
    cfg = trained_network(cfg)
    agents, sims = _agents(cfg), _sims(cfg)
    env = env_config(resolved(cfg))
    steps = sum(n for _, n in _segments(cfg, env.control_dt))
    every = _steps_per_frame(cfg, env.control_dt)
    require(
        steps >= every,
        "render.commands",
        f"{steps * env.control_dt:g} s in all",
        f"at least one frame's time (1 / render.fps = {every * env.control_dt:g} s)",
    )
    _check_sizes(cfg.render)
    require(isinstance(cfg.render.overlay, bool), "render.overlay", cfg.render.overlay, "a bool")
    for name in agents:
        if name == POLICY:
            policy_checkpoint(cfg, env, NO_POLICY)
        else:
            _trot(name)
    for name in sims:
        env_config({**resolved(cfg), "sim": _sim_config(cfg, name)})
    if "mujoco" in sims:
        recorder.require_offscreen_gl()


def _row(
    cfg: DictConfig, plain: dict, sim: str, agents: list[str], payload, steps: int
) -> recorder.Row:
    """One simulator's environment (episodes as long as the whole schedule) and its agents."""
    task = {**plain["task"], "max_episode_steps": steps + 1, "resample_s": None}
    env_cfg: EnvConfig = env_config({**plain, "sim": _sim_config(cfg, sim), "task": task})
    env = make_vector_env(len(agents), env_cfg, workers=1)
    made = [
        PolicyAgent(payload) if a == POLICY else TrotAgent(env_cfg, 1, env_cfg.control_dt, _trot(a))
        for a in agents
    ]
    return recorder.Row(sim, env, made, agents)


def run(cfg: DictConfig) -> None:
    import torch

    cfg = trained_network(cfg, say=True)
    seed_everything(cfg.seed)
    torch.set_num_threads(1)
    agents, sims = _agents(cfg), _sims(cfg)
    if "mujoco" in sims:
        recorder.require_offscreen_gl()
    plain = resolved(cfg)
    env_cfg = env_config(plain)
    dt = env_cfg.control_dt
    segments = _segments(cfg, dt)
    every = _steps_per_frame(cfg, dt)
    payload = policy_checkpoint(cfg, env_cfg, NO_POLICY) if POLICY in agents else None
    r = cfg.render
    camera = recorder.Camera(
        float(r.camera.distance),
        float(r.camera.azimuth_deg),
        float(r.camera.elevation_deg),
        float(r.camera.fov_deg),
        float(r.camera.target_height),
        int(r.width),
        int(r.height),
    )
    out = run_dir()
    save_config(cfg, out)
    fps = 1.0 / (every * dt)
    gif = None if r.gif.width is None else out / "video.gif"
    total = sum(n for _, n in segments)
    rows = [_row(cfg, plain, s, agents, payload, total) for s in sims]
    files = video.VideoFiles(out / "video.mp4", fps, gif, int(r.gif.every), r.gif.width)
    try:
        with Progress(disable=not sys.stderr.isatty(), transient=True) as progress:
            bar = progress.add_task("render", total=total)
            timing = recorder.record(
                rows,
                segments,
                camera,
                every,
                dt,
                int(cfg.seed),
                bool(r.overlay),
                files.add,
                lambda n: progress.advance(bar, n),
            )
        written = files.close()
    except BaseException:
        files.abort()
        raise
    finally:
        for row in rows:
            row.env.close()
    panels = [
        {
            "sim": row.sim,
            "agent": name,
            "falls": int(row.falls[i]),
            "violation_pct": {
                n: 100.0 * row.broken[i, k] / max(timing.steps, 1)
                for k, n in enumerate(KAPPA_NAMES)
            },
        }
        for row in rows
        for i, name in enumerate(row.names)
    ]
    frames_per_s = timing.frames / max(timing.render_s + timing.overlay_s, 1e-9)
    write_json(
        out / "summary.json",
        {
            "stage": "render",
            "seed": cfg.seed,
            "checkpoint": None if cfg.checkpoint is None else str(cfg.checkpoint),
            "agents": agents,
            "sims": sims,
            "fps": fps,
            "frames": timing.frames,
            "seconds": timing.steps * dt,
            "frame_size": [len(sims) * camera.height, len(agents) * camera.width],
            "panels": panels,
            "files": {p.suffix.lstrip("."): str(p) for p in written},
            "timing_s": {
                "simulation": timing.step_s,
                "camera": timing.render_s,
                "overlay_and_tiling": timing.overlay_s,
            },
            "rendered_frames_per_s": frames_per_s,
        },
    )
    for panel in panels:
        print(
            f"{panel['agent']} | {panel['sim']}: {panel['falls']} falls, kappa joint acc "
            f"{panel['violation_pct']['joint_acceleration']:.1f} % of steps"
        )
    print(f"wrote {timing.frames} frames at {fps:g} fps: " + ", ".join(str(p) for p in written))
