"""gcpo render beyond the policy (tests/test_pipeline.py renders the smoke run's): controllers
in both simulators side by side, and a MuJoCo without an offscreen OpenGL refused up front."""

from __future__ import annotations

import json

import numpy as np
from test_cli import gcpo, run_dirs


def test_two_controllers_in_both_simulators_tile_into_one_video(tmp_path):
    import imageio.v3 as iio

    args = ("debug=smoke", "actuator=pd", "render.agents=[trot,trot_omni]")
    res = gcpo(
        "render", *args, "render.sims=[pybullet,mujoco]", "render.gif.width=null", cwd=tmp_path
    )
    assert res.returncode == 0, res.stderr
    (out,) = run_dirs(tmp_path, "render")
    summary = json.loads((out / "summary.json").read_text())
    assert [(p["sim"], p["agent"]) for p in summary["panels"]] == [
        ("pybullet", "trot"),
        ("pybullet", "trot_omni"),
        ("mujoco", "trot"),
        ("mujoco", "trot_omni"),
    ]
    assert all(p["falls"] == 0 for p in summary["panels"])
    frames = iio.imread(out / "video.mp4")
    assert frames.shape == (summary["frames"], 2 * 120, 2 * 160, 3)
    assert not (out / "video.gif").exists() and "gif" not in summary["files"]
    # the two rows are two engines' pictures: MuJoCo's sky and lighting differ from PyBullet's
    top, bottom = frames[-1, :120].astype(float), frames[-1, 120:].astype(float)
    assert np.abs(top - bottom).mean() > 5


def test_mujoco_without_an_offscreen_gl_is_refused_before_any_output(tmp_path):
    """A GL MuJoCo cannot open (a name it does not know, so the test means the same on every
    machine; a server without EGL or OSMesa takes the same path) is one line, exit 2."""
    res = gcpo(
        "render",
        "debug=smoke",
        "actuator=pd",
        "render.agents=[trot]",
        "render.sims=[mujoco]",
        cwd=tmp_path,
        env={"MUJOCO_GL": "nogl"},
    )
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("gcpo: error:")]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert "render.sims: mujoco needs an offscreen OpenGL and MUJOCO_GL=nogl" in lines[0]
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "outputs").exists()
