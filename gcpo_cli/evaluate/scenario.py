"""Scenarios and their variants: what each evaluation episode runs with.

A scenario (``conf/scenario/<name>.yaml``) is a command schedule, a number of episodes and a
``grid`` of perturbations; every point of the grid is a *variant*, run ``episodes`` times. The
command-line knobs (``perturb.*``, ``--delay-ms`` ...) replace the grid's values for their key,
so ``scenario=delay --delay-ms 17.5`` runs one variant and ``--delay-ms 17.5`` adds a delay to
any scenario. Perturbations split in two: those that change the environment (gravity, payload,
a weak drive, the control rate) make separate batches; delays and pushes differ per instance
inside one batch.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields

import numpy as np

from gcpo_cli.env.commands import Segment, parse_schedule
from gcpo_cli.errors import require
from gcpo_cli.robot import JOINT_NAMES

WEAK_KP = 24.0  # Nm/rad, the paper's weak actuator (the others at 48)


@dataclass(frozen=True)
class Perturbation:
    delay_ms: float = 0.0
    gravity: float | None = None  # m/s^2; None: sim.gravity
    push_n: float = 0.0
    push_s: float = 0.0
    push_deg: float = 0.0
    weak_joint: str | None = None
    weak_kp: float = WEAK_KP
    payload: float = 0.0  # fraction of the base mass added
    control_hz: float | None = None  # None: every control step (400 Hz)

    def env_key(self) -> tuple:
        """The fields that need an environment of their own."""
        return (self.gravity, self.payload, self.weak_joint, self.weak_kp, self.control_hz)

    def label(self) -> str:
        """Short, for tables: 'd<=17.5ms', '100N 1s 90deg', 'LF_KFE kp24', 'g=1.62' ..."""
        parts = []
        if self.delay_ms:
            parts.append(f"d<={self.delay_ms:g}ms")
        if self.gravity is not None:
            parts.append(f"g={self.gravity:g}")
        if self.push_n and self.push_s:
            parts.append(f"{self.push_n:g}N {self.push_s:g}s {self.push_deg:g}deg")
        if self.weak_joint is not None:
            parts.append(f"{self.weak_joint} kp{self.weak_kp:g}")
        if self.payload:
            parts.append(f"+{100 * self.payload:g}% base mass")
        if self.control_hz is not None:
            parts.append(f"{self.control_hz:g}Hz")
        return " ".join(parts) or "nominal"

    def as_row(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Scenario:
    name: str
    title: str
    segments: list[Segment]
    episodes: int
    variants: list[Perturbation]
    headline: dict  # the grid point the combined table quotes
    paper: dict  # metric -> the paper's figure, as text
    push_at_steps: int
    trace_episodes: int | None
    time_scale: float  # evaluate.duration_scale: pushes are shortened with the schedule
    extras: tuple[str, ...]  # what it adds to the common tables (gcpo_cli/evaluate/extras.py)
    figures: str | None  # how the combined table quotes it (evaluate/summaries.py, FIGURES)
    max_survived: tuple[str, ...]  # grid keys quoted as the largest value with no fall

    @property
    def steps(self) -> int:
        return sum(s.steps for s in self.segments)


def check(p: Perturbation, control_dt: float, kp: float, key: str) -> None:
    """Physical ranges, with the valid range in the message."""
    require(0.0 <= p.delay_ms <= 200.0, f"{key}.delay_ms", p.delay_ms, "a delay in [0, 200] ms")
    if p.gravity is not None:
        require(0.0 < p.gravity <= 30.0, f"{key}.gravity", p.gravity, "gravity in (0, 30] m/s^2")
    require(0.0 <= p.push_n <= 1000.0, f"{key}.push_n", p.push_n, "a force in [0, 1000] N")
    require(0.0 <= p.push_s <= 60.0, f"{key}.push_s", p.push_s, "a duration in [0, 60] s")
    require(
        p.push_n == 0 or p.push_s > 0,
        f"{key}.push_s",
        p.push_s,
        f"a duration > 0 s with push_n = {p.push_n} N (--push-s)",
    )
    require(
        p.weak_joint is None or p.weak_joint in JOINT_NAMES,
        f"{key}.weak_joint",
        p.weak_joint,
        f"one of {list(JOINT_NAMES)}",
    )
    require(0.0 < p.weak_kp <= 10 * kp, f"{key}.weak_kp", p.weak_kp, f"a gain in (0, {10 * kp}]")
    require(0.0 <= p.payload <= 2.0, f"{key}.payload", p.payload, "a base-mass fraction in [0, 2]")
    if p.control_hz is not None:
        base = 1.0 / control_dt
        k = base / p.control_hz if p.control_hz > 0 else math.inf
        require(
            k >= 1 and abs(k - round(k)) < 1e-6,
            f"{key}.control_hz",
            p.control_hz,
            f"{base:g}/k Hz for an integer k >= 1 (e.g. {base:g}, {base / 2:g}, {base / 4:g})",
        )


def decimation(p: Perturbation, control_dt: float) -> int:
    """Control steps per controller query."""
    return 1 if p.control_hz is None else int(round(1.0 / (control_dt * p.control_hz)))


def _perturbation(values: Mapping, key: str) -> Perturbation:
    names = {f.name for f in fields(Perturbation)}
    for name in values:
        require(name in names, f"{key}.{name}", values[name], f"a key in {sorted(names)}")
    typed = {}
    for name, value in values.items():
        if value is None or name == "weak_joint":
            typed[name] = value
        else:
            require(isinstance(value, int | float), f"{key}.{name}", value, "a number")
            typed[name] = float(value)
    return Perturbation(**typed)


def variants(grid: Mapping, perturb: Mapping, key: str) -> list[Perturbation]:
    """Every point of ``grid`` (a mapping key -> list), with the set ``perturb`` keys replacing
    the grid's; duplicates dropped, order kept."""
    axes = {name: list(values) for name, values in grid.items()}
    for name, values in axes.items():
        require(len(values) > 0, f"{key}.grid.{name}", values, "a non-empty list")
    for name, value in perturb.items():
        if value is not None:
            axes[name] = [value]
    points = [dict(zip(axes, combo, strict=True)) for combo in itertools.product(*axes.values())]
    out: list[Perturbation] = []
    for point in points or [{}]:
        p = _perturbation(point, key)
        if p not in out:
            out.append(p)
    return out


def load(name: str, cfg: Mapping, perturb: Mapping, ev: Mapping, control_dt: float, kp: float):
    """A :class:`Scenario` from its config, durations scaled by ``evaluate.duration_scale``."""
    key = f"scenarios.{name}"
    scale = float(ev["duration_scale"])
    segments = parse_schedule(cfg["schedule"], f"{key}.schedule", control_dt, scale=scale)
    require(len(segments) > 0, f"{key}.schedule", [], "at least one segment")
    restarts = [k for k, s in enumerate(segments) if s.restart]
    require(
        not restarts,
        f"{key}.schedule[{restarts[0] if restarts else 0}].restart",
        True,
        "false (an evaluation episode runs its whole schedule)",
    )
    episodes = ev["episodes"] if ev["episodes"] is not None else cfg["episodes"]
    require(
        isinstance(episodes, int) and episodes >= 1, f"{key}.episodes", episodes, "an integer >= 1"
    )
    found = variants(cfg.get("grid") or {}, perturb, key)
    push_at = float(cfg.get("push_at_s", ev["push_at_s"])) * scale
    require(push_at >= 0, f"{key}.push_at_s", push_at, "a time >= 0 s")
    for v in found:
        check(v, control_dt, kp, "perturb")
    trace = cfg.get("trace_episodes", ev["trace_episodes"])
    return Scenario(
        name=name,
        title=str(cfg.get("title", name)),
        segments=segments,
        episodes=int(episodes),
        variants=found,
        headline=dict(cfg.get("headline") or {}),
        paper=dict(cfg.get("paper") or {}),
        push_at_steps=int(round(push_at / control_dt)),
        trace_episodes=None if trace is None else int(trace),
        time_scale=scale,
        extras=tuple(cfg.get("extras") or ()),
        figures=cfg.get("figures"),
        max_survived=tuple(cfg.get("max_survived") or ()),
    )


def apply_to_env(plain: dict, p: Perturbation) -> dict:
    """The environment config for one batch: gravity, payload, weak drive (a copy)."""
    out = copy.deepcopy(plain)
    if p.gravity is not None:
        out["sim"]["gravity"] = p.gravity
    if p.payload:
        scale = out["robot"].get("link_mass_scale", 1.0)
        scale = np.broadcast_to(np.asarray(scale, dtype=float), (13,)).copy()
        scale[0] *= 1.0 + p.payload  # link 0 is the base
        out["robot"]["link_mass_scale"] = scale.tolist()
    if p.weak_joint is not None:
        gains = np.ones(len(JOINT_NAMES))
        gains[JOINT_NAMES.index(p.weak_joint)] = p.weak_kp / float(out["actuator"]["kp"])
        out["actuator"]["position_gain_scale"] = gains.tolist()
    return out


def push_force(p: Perturbation) -> np.ndarray:
    """World-frame force (3,) N; the robot starts facing +x, so 0 deg pushes it forward."""
    angle = math.radians(p.push_deg)
    return np.array([p.push_n * math.cos(angle), p.push_n * math.sin(angle), 0.0])
