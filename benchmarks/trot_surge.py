"""The trot's forward surge: how much of its velocity-tracking error is the gait's own oscillation.

The learning benchmark's clones track 0.8 m/s no better than their teacher (issue "A policy that
walks"), and the teacher's error there is mostly a surge at the step frequency: an inverted
pendulum over each stance pair (BENCHMARKS.md "Reference controller", "the forward surge").
This steps the trot controller (randomisation and eta off, the drives the policy trains on) at
each ``--speeds`` command for ``--seconds`` and splits the settled forward error into its mean
and the oscillation about it, with the share of the oscillation's power within 0.5 Hz of the
step frequency (two steps per gait period). Prints one JSON line; ``--figure`` also plots the
error averaged over the gait cycle.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

import numpy as np

from gcpo_cli.control.trot import TrotController
from gcpo_cli.control.trot_params import TrotParams
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.hydra_configs import group_option


def surge(
    overrides: list[str], controller: str, speed: float, envs: int, seconds: float, settle: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """Per-step forward error, gait phase and two-feet flags (steps, envs) after ``settle`` s,
    the control step and the gait period at that speed (fast.period may schedule it)."""
    cfg = env_config(overrides=overrides)
    params = TrotParams.from_config(group_option("controller", controller, stage="gen_reference"))
    env = make_vector_env(envs, cfg)
    trot = TrotController.for_env(cfg, envs, params)
    commands = np.tile([speed, 0.0, 0.0], (envs, 1))
    obs, _ = env.reset(seed=0, options={"command": commands})
    error, phase, feet = [], [], []
    for t in range(int(round(seconds / cfg.control_dt))):
        obs, _, term, trunc, info = env.step(trot.act(obs))
        if t * cfg.control_dt >= settle:
            error.append(info["base_twist"][:, 0] - speed)
            phase.append(trot.phase.copy())
            feet.append(info["contacts"].sum(axis=1) >= 2)
        if (term | trunc).any():  # a fall: start that environment again
            trot.reset(np.flatnonzero(term | trunc))
            env.set_command(commands)
    env.close()
    period = float(params.scheduled(np.array([speed]))["period"][0, 0])
    return np.array(error), np.array(phase), np.array(feet), cfg.control_dt, period


def split(error: np.ndarray, dt: float, period: float) -> dict[str, float]:
    """Mean, oscillation and the oscillation's power share at the step frequency 2 / period."""
    wobble = error - error.mean(axis=0)
    freq = np.fft.rfftfreq(len(error), dt)
    power = (np.abs(np.fft.rfft(wobble, axis=0)) ** 2).sum(axis=1)
    near = np.abs(freq - 2.0 / period) <= 0.5
    return {
        "rms": float(np.sqrt(np.mean(error**2))),
        "mean": float(error.mean()),
        "oscillation": float(np.sqrt(np.mean(wobble**2))),
        "step_frequency_share": float(power[near].sum() / power.sum()),
    }


def cycle_profile(error: np.ndarray, phase: np.ndarray, bins: int = 50) -> np.ndarray:
    """The error about its mean, averaged in ``bins`` bins of the controller's gait phase."""
    which = np.minimum((phase * bins).astype(int), bins - 1).ravel()
    total = np.bincount(which, (error - error.mean()).ravel(), minlength=bins)
    return total / np.maximum(np.bincount(which, minlength=bins), 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    default_net = "pretrained/anydrive.pt" if Path("pretrained/anydrive.pt").exists() else None
    parser.add_argument("--net", default=default_net, help="actuator network (.pt)")
    parser.add_argument("--controller", default="trot_omni", help="a conf/controller option")
    parser.add_argument("--speeds", default="0.5,0.8", help="forward commands, m/s")
    parser.add_argument("--envs", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=9.0)
    parser.add_argument("--settle", type=float, default=1.0)
    parser.add_argument("--figure", type=Path, default=None, help="a PNG of the cycle profile")
    args = parser.parse_args()
    drives = ["actuator=net", f"actuator.path={args.net}"] if args.net else ["actuator=sea"]
    overrides = [*drives, "constraints.eta.enabled=false", "task.max_episode_steps=100000"]
    rows, profiles = {}, {}
    for speed in (float(v) for v in args.speeds.split(",")):
        error, phase, feet, dt, period = surge(
            overrides, args.controller, speed, args.envs, args.seconds, args.settle
        )
        rows[f"{speed:g}"] = {
            **split(error, dt, period),
            "two_feet_pct": 100 * float(feet.mean()),
            "period_s": period,
        }
        profiles[speed] = cycle_profile(error, phase)
    line = {
        "benchmark": "trot_surge",
        "controller": args.controller,
        "actuator": drives[0].split("=")[1],
        "m_per_s": {k: {n: round(v, 4) for n, v in r.items()} for k, r in rows.items()},
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(line))
    if args.figure is not None:
        _plot(profiles, args.controller, args.figure)


def _plot(profiles: dict, controller: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for speed, profile in profiles.items():
        phase = (np.arange(len(profile)) + 0.5) / len(profile)
        ax.plot(phase, profile, label=f"{speed:g} m/s")
    for touchdown in (0.0, 0.5):  # the pairs touch down at leg phase 0 (LF+RH) and 0.5 (RF+LH)
        ax.axvline(touchdown, color="grey", lw=0.6, ls=":")
    ax.axhline(0.0, color="black", lw=0.5)
    ax.set_xlabel("gait phase (one period)")
    ax.set_ylabel("forward speed − its mean [m/s]")
    ax.set_title(f"{controller}: forward speed over the gait cycle")
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
