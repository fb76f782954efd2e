"""Which of the paper's randomised robots the reference controller falls with, by episode draw.

Issue "The reference controller" asks for 0 falls under ``randomization=paper`` at full
strength; `gcpo gen-reference randomization=paper` counts the falls but not the robots. This
steps a controller option on the drives the policy trains on, randomisation at full strength
(s_c 1) and DART's noise on the executed targets (``--noise``, rad; η off, so that only a fall
ends an episode), ``--stand`` seconds at rest and then ``--seconds`` at the command per
episode (gen-reference's default schedule starts at rest too): ``--envs`` episodes per command
and round, each from a fresh reset, and records each episode's draw (``env.draws``: torque
scale s_t, gravity, total mass, the damping filter's gain, the control step) and whether it
fell. Prints one JSON line: falls by command and by torque-scale bin, and each draw's mean
over the fallen and the standing episodes.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from gcpo_cli.control.trot_params import TrotParams
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.settings import ETA_NAMES
from gcpo_cli.evaluate.agents import TrotAgent
from gcpo_cli.hydra_configs import group_option
from gcpo_cli.reference.perturbations import ActionNoise, NoiseInjector

FALL = ETA_NAMES.index("fall")
TORQUE_BINS = (0.5, 0.6, 0.7, 0.8, 1.0, 1.5, 2.0)  # the paper's s_t ~ U[0.5, 2]
DRAWS = ("torque_scale", "gravity", "mass", "k_damp", "control_dt")


def episodes(
    env, cfg, params: TrotParams, twist: list[float], stand: float, seconds: float,
    noise: float, seed: int,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(N, len(DRAWS)) draws of ``env``'s N environments reset at ``seed``, standing for
    ``stand`` seconds and then commanded ``twist`` for ``seconds``, and whether each fell."""
    envs = env.num_envs
    trot = TrotAgent(cfg, envs, cfg.control_dt, params)
    perturb = NoiseInjector(ActionNoise(noise, "constant", 1), envs, seed)
    commands = np.zeros((envs, 3))
    obs, _ = env.reset(seed=seed, options={"command": commands})
    draws = np.array([[d.scalars()[name] for name in DRAWS] for d in env.draws])
    fell = np.zeros(envs, dtype=bool)
    standing = int(round(stand / cfg.control_dt))
    for t in range(standing + int(round(seconds / cfg.control_dt))):
        if t == standing:
            commands = np.tile(twist, (envs, 1)).astype(float)
            env.set_command(commands)
        obs, _, term, trunc, info = env.step(perturb(trot.act(obs)))
        fell |= term & info["eta"][:, FALL]
        if (term | trunc).any():  # the episode's verdict is in; the rest only keeps stepping
            trot.reset(np.flatnonzero(term | trunc))
            env.set_command(commands)
    return draws, fell


def by_torque_scale(scale: np.ndarray, fell: np.ndarray) -> dict[str, list[int]]:
    """[fallen, episodes] per bin of TORQUE_BINS of the episodes' torque scales (the last bin
    closed at 2, the top of the paper's range)."""
    bins = {}
    for lo, hi in zip(TORQUE_BINS[:-1], TORQUE_BINS[1:], strict=True):
        last = hi == TORQUE_BINS[-1]
        inside = (scale >= lo) & ((scale < hi) | last)
        bins[f"[{lo}, {hi}{']' if last else ')'}"] = [int(fell[inside].sum()), int(inside.sum())]
    return bins


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    default_net = "pretrained/anydrive.pt" if Path("pretrained/anydrive.pt").exists() else None
    parser.add_argument("--net", default=default_net, help="actuator network (.pt)")
    parser.add_argument("--controller", default="trot_damped_liftoff")
    parser.add_argument(
        "--commands",
        default="0.25,0,0;0.5,0,0;0.8,0,0;0,0.3,0;0,-0.3,0;0,0,-0.5",
        help="';'-separated twists vx,vy,yaw",
    )
    parser.add_argument("--noise", type=float, default=0.05, help="DART noise std (rad)")
    parser.add_argument("--envs", type=int, default=16, help="episodes per command and round")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=5.0, help="per episode, commanded")
    parser.add_argument(
        "--stand", type=float, default=1.0, help="s at rest before the command (gen-reference's)"
    )
    parser.add_argument(
        "--set", action="append", default=[], help="a controller key=value (repeatable)"
    )
    args = parser.parse_args()
    option = group_option("controller", args.controller, stage="gen_reference")
    OmegaConf.set_struct(option, False)  # --set fast.<gain>; TrotParams rejects unknown keys
    params = TrotParams.from_config(OmegaConf.merge(option, OmegaConf.from_dotlist(args.set)))
    drives = ["actuator=net", f"actuator.path={args.net}"] if args.net else ["actuator=sea"]
    cfg = env_config(
        overrides=[
            *drives,
            "randomization=paper",
            "constraints.eta.enabled=false",
            "task.max_episode_steps=100000",
        ]
    )
    commands = args.commands.split(";")
    env = make_vector_env(args.envs, cfg)
    runs = []
    for round_ in range(args.rounds):
        for k, text in enumerate(commands):
            twist = [float(v) for v in text.split(",")]
            seed = 1000 * round_ + k
            drawn = episodes(env, cfg, params, twist, args.stand, args.seconds, args.noise, seed)
            runs.append((text, *drawn))
    env.close()
    which = np.array([text for text, d, _ in runs for _ in d])
    draws = np.concatenate([d for _, d, _ in runs])
    fell = np.concatenate([f for *_, f in runs])
    scale = draws[:, 0]
    means = {
        group: {name: round(float(draws[mask, i].mean()), 5) for i, name in enumerate(DRAWS)}
        for group, mask in (("fell", fell), ("stood", ~fell))
        if mask.any()
    }
    line = {
        "benchmark": "trot_randomisation_falls",
        "controller": args.controller,
        "set": args.set,
        "actuator": drives[0].split("=")[1],
        "noise_rad": args.noise,
        "stand_s": args.stand,
        "seconds": args.seconds,
        "falls": [int(fell.sum()), len(fell)],
        "falls_by_command": {c: int(fell[which == c].sum()) for c in commands},
        "falls_by_torque_scale": by_torque_scale(scale, fell),
        "draw_means": means,
        "min_torque_scale_fallen": round(float(scale[fell].min()), 3) if fell.any() else None,
        "max_torque_scale_fallen": round(float(scale[fell].max()), 3) if fell.any() else None,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(line))


if __name__ == "__main__":
    main()
