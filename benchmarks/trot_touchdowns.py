"""Where the reference controller breaks the κ joint-acceleration limit: by gait event.

Issue "The reference controller" asks for κ q̈ ≤ 5 % of steps on every command and at most one η
termination per environment-minute under DART noise; a clone inherits its teacher's violations
and adds to them (issue "A policy that walks"). This steps a controller option (randomisation and
η off, the drives the policy trains on) at each ``--commands`` twist for ``--seconds``, optionally
through DART's noise on the executed targets (``--noise``, rad), and sorts every joint-step over
the κ limit (300 rad/s²) by what the simulator's foot contacts say of that joint's leg: the
touchdown step, one of the ``WINDOW`` stance steps after it, a lift-off step, one of the
``WINDOW`` swing steps after it, or later stance / swing (a foot's first steps in the recording,
whose last change it did not see, count as later). It also counts the
touchdowns whose foot leaves the ground again within ``BOUNCE`` steps (bounces) and the
joint-steps over the η limit (5,000 rad/s²: what ends a training episode) with their events.
``--checkpoint`` steps a trained policy instead (its mean action): where a clone breaks the
limit more often than its teacher. And how the feet land: the median speed of a landing foot
(world frame, the step before its contact) down and along the ground, and the median of its
leg's largest |q̈| on the touchdown step. For the trot, the same joint-steps by the step of its
half gait cycle (its clock: 0 where a diagonal pair touches down) and by joint, for the pair
that lands there and the pair that swings (``kappa_by_half_cycle``). Prints one JSON line.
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
from gcpo_cli.env.settings import EnvConfig
from gcpo_cli.evaluate.agents import PolicyAgent, TrotAgent
from gcpo_cli.hydra_configs import group_option
from gcpo_cli.reference.perturbations import ActionNoise, NoiseInjector
from gcpo_cli.rl.checkpoint import check_checkpoint, load_checkpoint

WINDOW = 12  # control steps (30 ms) that count as "just after" a touchdown or a lift-off
BOUNCE = 20  # a touchdown whose foot lifts within this many steps (50 ms) bounced
EVENTS = ("touchdown", "stance_after_air", "stance", "liftoff", "swing_after_contact", "swing")
HALF_CYCLE_BINS = 10  # kappa_by_half_cycle: bins over the half gait cycle
JOINTS = ("HAA", "HFE", "KFE")


def agent(cfg: EnvConfig, envs: int, params: TrotParams, checkpoint: Path | None):
    """The trot controller, or the policy of ``checkpoint`` (evaluate's agents)."""
    if checkpoint is None:
        return TrotAgent(cfg, envs, cfg.control_dt, params)
    payload = load_checkpoint(checkpoint)
    check_checkpoint(payload, checkpoint, cfg)
    return PolicyAgent(payload)


def rollout(
    overrides: list[str],
    params: TrotParams,
    checkpoint: Path | None,
    twist: list[float],
    envs: int,
    seconds: float,
    noise: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None, float]:
    """Joint accelerations (T, N, 12), foot contacts (T, N, 4), foot velocities (T, N, 4, 3)
    and the trot's clock (T, N; None for a policy) of every step after the first second, and
    the κ limit."""
    cfg = env_config(overrides=overrides)
    env = make_vector_env(envs, cfg)
    actor = agent(cfg, envs, params, checkpoint)
    perturb = NoiseInjector(ActionNoise(noise, "constant", 1), envs, 0)
    commands = np.tile(twist, (envs, 1))
    obs, _ = env.reset(seed=0, options={"command": commands})
    qdd, contacts, foot_vel, clock = [], [], [], []
    for t in range(int(round(seconds / cfg.control_dt))):
        action = actor.act(obs)
        phase = actor.trot.phase.copy() if isinstance(actor, TrotAgent) else None
        obs, _, term, trunc, info = env.step(perturb(action))
        if t * cfg.control_dt >= 1.0:
            clock.append(phase)
            qdd.append(info["joint_acceleration"])
            contacts.append(info["contacts"])
            foot_vel.append(env.state.foot_vel.copy())  # one process: the batched env's state
        if (term | trunc).any():
            actor.reset(np.flatnonzero(term | trunc))
            env.set_command(commands)
    env.close()
    limit = cfg.constraints.kappa.joint_acceleration
    clock = None if checkpoint is not None else np.array(clock)
    return np.array(qdd), np.array(contacts), np.array(foot_vel), clock, limit


def events(contacts: np.ndarray) -> np.ndarray:
    """(T, N, 4) index into EVENTS for every step of every foot, from its contact history."""
    c = contacts.astype(bool)
    prev = np.concatenate([c[:1], c[:-1]])
    # steps since the foot was last in the air / on the ground; unseen before the recording
    since_air = np.full(c.shape, WINDOW + 1)
    since_ground = np.full(c.shape, WINDOW + 1)
    for t in range(1, len(c)):
        since_air[t] = np.where(c[t - 1], since_air[t - 1] + 1, 0)
        since_ground[t] = np.where(c[t - 1], 0, since_ground[t - 1] + 1)
    out = np.where(
        c,
        np.where(~prev, 0, np.where(since_air <= WINDOW, 1, 2)),
        np.where(prev, 3, np.where(since_ground <= WINDOW, 4, 5)),
    )
    return out


def touchdowns(contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(step, environment, leg) of every touchdown: the foot in the air at the step, down at
    the next."""
    c = contacts.astype(bool)
    return np.nonzero(~c[:-1] & c[1:])


def bounces(contacts: np.ndarray) -> tuple[int, int]:
    """Touchdowns, and those whose foot leaves the ground again within BOUNCE steps."""
    c = contacts.astype(bool)
    lifted = c[:-1] & ~c[1:]
    landed = touchdowns(contacts)
    bounced = 0
    for t, e, leg in zip(*landed, strict=True):
        later = np.flatnonzero(lifted[t + 1 :, e, leg])
        bounced += bool(len(later) and later[0] + 1 < BOUNCE)
    return len(landed[0]), bounced


def landings(qdd: np.ndarray, contacts: np.ndarray, foot_vel: np.ndarray) -> dict:
    """How the feet meet the ground: medians over the touchdowns of the landing foot's speed
    down and along the ground the step before its contact, and of its leg's largest |q̈| on
    the touchdown step (a foot stopped within one 2.5 ms step by the rigid ground)."""
    t, e, leg = touchdowns(contacts)
    if not len(t):
        return {}
    before = foot_vel[t, e, leg]  # the step before the contact (index t of the pair t, t + 1)
    joints = np.abs(qdd[t + 1, e][np.arange(len(t))[:, None], 3 * leg[:, None] + np.arange(3)])
    return {
        "down_m_s": round(float(np.median(-before[:, 2])), 3),
        "along_m_s": round(float(np.median(np.linalg.norm(before[:, :2], axis=1))), 3),
        "peak_qdd": round(float(np.median(joints.max(axis=1)))),
    }


def by_half_cycle(qdd: np.ndarray, clock: np.ndarray, limit: float) -> dict[str, list[int]]:
    """Joint-steps over the κ limit by bin of the half gait cycle the trot's ``clock`` (T, N)
    was at when it acted: the step on which a diagonal pair's clock touches down (LF+RH at
    phase 0, RF+LH at 0.5) opens bin 0, and the rows are the joints of that landing pair and
    of the other (swinging) pair, front and hind; rows without a count are left out."""
    over = np.abs(qdd) > limit  # (T, N, 12): legs LF, RF, LH, RH x HAA, HFE, KFE
    half = np.floor((2.0 * clock % 1.0) * HALF_CYCLE_BINS).astype(int)
    half = half.clip(0, HALF_CYCLE_BINS - 1)
    lf_rh_landed = clock % 1.0 < 0.5  # LF+RH touched down at this half's start
    rows = {}
    for leg in range(4):
        landed = lf_rh_landed if leg in (0, 3) else ~lf_rh_landed
        end = "front" if leg < 2 else "hind"
        for role, in_role in (("landing", landed), ("swinging", ~landed)):
            for j, name in enumerate(JOINTS):
                hits = half[over[..., 3 * leg + j] & in_role]
                counts = np.bincount(hits, minlength=HALF_CYCLE_BINS)
                key = f"{role}_{end}_{name}"  # LF and RF add up, as do LH and RH
                rows[key] = rows.get(key, 0) + counts
    return {key: [int(c) for c in counts] for key, counts in rows.items() if counts.any()}


def split(qdd: np.ndarray, contacts: np.ndarray, limit: float, eta_limit: float) -> dict:
    """Steps over the κ limit, and the joint-steps over the κ and η limits by gait event."""
    event = np.repeat(events(contacts), 3, axis=2)  # each leg's event for its three joints
    kappa, eta = np.abs(qdd) > limit, np.abs(qdd) > eta_limit
    touchdowns, bounced = bounces(contacts)
    return {
        "kappa_qdd_pct": round(100 * float(kappa.any(axis=2).mean()), 2),
        "kappa_joint_steps": {name: int(kappa[event == k].sum()) for k, name in enumerate(EVENTS)},
        "eta_joint_steps": {name: int(eta[event == k].sum()) for k, name in enumerate(EVENTS)},
        "touchdowns": touchdowns,
        "bounced_pct": round(100 * bounced / max(touchdowns, 1), 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    default_net = "pretrained/anydrive.pt" if Path("pretrained/anydrive.pt").exists() else None
    parser.add_argument("--net", default=default_net, help="actuator network (.pt)")
    parser.add_argument(
        "--controller", default="trot_force_torque", help="a conf/controller option"
    )
    parser.add_argument(
        "--commands", default="0.5,0,0;0,0.5,0;1,0,0", help="';'-separated twists vx,vy,yaw"
    )
    parser.add_argument("--noise", type=float, default=0.0, help="DART noise std (rad)")
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument(
        "--set", action="append", default=[], help="a controller key=value (repeatable)"
    )
    parser.add_argument("--checkpoint", type=Path, default=None, help="a policy instead (.pt)")
    args = parser.parse_args()
    option = group_option("controller", args.controller, stage="gen_reference")
    # --set fast.<gain> may add a scheduled gain; TrotParams still rejects an unknown key
    OmegaConf.set_struct(option, False)
    params = TrotParams.from_config(OmegaConf.merge(option, OmegaConf.from_dotlist(args.set)))
    drives = ["actuator=net", f"actuator.path={args.net}"] if args.net else ["actuator=sea"]
    overrides = [*drives, "constraints.eta.enabled=false", "task.max_episode_steps=100000"]
    eta_limit = env_config(overrides=overrides).constraints.eta.joint_acceleration
    rows = {}
    for text in args.commands.split(";"):
        twist = [float(v) for v in text.split(",")]
        qdd, contacts, foot_vel, clock, limit = rollout(
            overrides, params, args.checkpoint, twist, args.envs, args.seconds, args.noise
        )
        rows[text] = split(qdd, contacts, limit, eta_limit)
        rows[text]["landing"] = landings(qdd, contacts, foot_vel)
        if clock is not None:
            rows[text]["kappa_by_half_cycle"] = by_half_cycle(qdd, clock, limit)
    line = {
        "benchmark": "trot_touchdowns",
        "controller": args.controller if args.checkpoint is None else None,
        "checkpoint": None if args.checkpoint is None else str(args.checkpoint),
        "set": args.set,
        "actuator": drives[0].split("=")[1],
        "noise_rad": args.noise,
        "commands": rows,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(line))


if __name__ == "__main__":
    main()
