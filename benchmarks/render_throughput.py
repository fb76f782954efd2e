"""What a video costs: gcpo render's loop with and without frames, per engine, same run.

One panel (controller trot_omni on the ideal PD drives, 0.5 m/s forward, randomisation off),
480 x 360 px at 25 fps of simulated time (a frame every 16 control steps), overlay on, the MP4
encoded as gcpo render does. Per round and engine: the loop without a camera (frames never
due), then with one. Reports, as medians over alternating rounds: rendered frames per wall
second (camera + overlay + encoding), the real-time factor with rendering (simulated seconds
per wall second) and the control steps per second of the loop without it; MuJoCo needs an
offscreen OpenGL (MUJOCO_GL=egl, set here when unset) and is left out without one. Prints one
JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from gcpo_cli.control.trot import TrotParams
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.errors import GcpoError
from gcpo_cli.evaluate.agents import TrotAgent
from gcpo_cli.hydra_configs import group_option
from gcpo_cli.render import recorder, video

CAMERA = recorder.Camera(2.2, 120.0, -20.0, 45.0, 0.35, 480, 360)


def loop(sim: str, seconds: float, frames: bool) -> dict:
    cfg = env_config(overrides=["actuator=pd", f"sim={sim}"])
    dt = cfg.control_dt
    env = make_vector_env(1, cfg)
    trot = TrotParams.from_config(group_option("controller", "trot_omni", stage="gen_reference"))
    row = recorder.Row(sim, env, [TrotAgent(cfg, 1, dt, trot)], ["trot_omni"])
    steps = int(round(seconds / dt))
    every = 16 if frames else steps + 1
    encode = [0.0]
    with tempfile.TemporaryDirectory() as tmp:
        files = video.VideoFiles(Path(tmp) / "v.mp4", 1 / (every * dt), None, 1, None)

        def add(frame: np.ndarray) -> None:
            tick = time.perf_counter()
            files.add(frame)
            encode[0] += time.perf_counter() - tick

        start = time.perf_counter()
        segments = [(np.array([0.5, 0, 0]), steps)]
        timing = recorder.record([row], segments, CAMERA, every, dt, 0, True, add)
        files.close() if frames else files.abort()
        wall = time.perf_counter() - start
    env.close()
    drawn = timing.render_s + timing.overlay_s  # overlay_s includes the hand-off to add()
    return {
        "wall_s": wall,
        "steps_per_s": steps / timing.step_s,
        "frames_per_s": timing.frames / drawn if timing.frames else None,
        "camera_s_per_frame": timing.render_s / timing.frames if timing.frames else None,
        "encode_s_per_frame": encode[0] / timing.frames if timing.frames else None,
        "realtime_factor": steps * dt / wall,
    }


def mujoco_gl() -> bool:
    try:
        recorder.require_offscreen_gl()
    except GcpoError:
        return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=4.0, help="simulated per measurement")
    args = parser.parse_args()
    sims = ["pybullet", *(["mujoco"] if mujoco_gl() else [])]
    runs: dict[str, list[dict]] = {f"{s}_{k}": [] for s in sims for k in ("off", "on")}
    for _ in range(args.rounds):
        for sim in sims:
            runs[f"{sim}_off"].append(loop(sim, args.seconds, frames=False))
            runs[f"{sim}_on"].append(loop(sim, args.seconds, frames=True))

    def median(key: str, field: str) -> float:
        return round(statistics.median(r[field] for r in runs[key]), 4)

    result = {"benchmark": "render_throughput", "frame_px": [CAMERA.width, CAMERA.height]}
    for sim in sims:
        result |= {
            f"{sim}_frames_per_s": median(f"{sim}_on", "frames_per_s"),
            f"{sim}_camera_ms_per_frame": 1000 * median(f"{sim}_on", "camera_s_per_frame"),
            f"{sim}_encode_ms_per_frame": 1000 * median(f"{sim}_on", "encode_s_per_frame"),
            f"{sim}_realtime_factor_rendering": median(f"{sim}_on", "realtime_factor"),
            f"{sim}_realtime_factor_without": median(f"{sim}_off", "realtime_factor"),
            f"{sim}_loop_steps_per_s_without": median(f"{sim}_off", "steps_per_s"),
        }
    result |= {
        "mujoco_gl": os.environ.get("MUJOCO_GL") if "mujoco" in sims else None,
        "rounds": args.rounds,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
