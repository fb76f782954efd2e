"""``gcpo plot KIND``: which function draws each kind, and what it reads."""

from __future__ import annotations

from pathlib import Path

from gcpo_cli.errors import GcpoError
from gcpo_cli.plot import actuator, evaluation, joints, training
from gcpo_cli.plot.figure import FORMATS

KINDS = {  # kind -> (stage whose run directories it reads, what it draws)
    "kde": ("evaluate", "KDE of joint velocity/acceleration vs forward velocity, per joint"),
    "scatter": ("evaluate", "the same as scatter plots with the hard-constraint limits"),
    "curves": ("train", "a metrics.csv column (--y) vs environment steps; seeds as bands"),
    "tracking": ("evaluate", "commanded vs measured twist over time; RMS error per command"),
    "torque": ("evaluate", "summed joint torque vs measured forward velocity"),
    "sims": ("compare-sims", "reward curves per simulator / actuator model; time bars"),
    "actuator": ("fit-actuator", "network vs measured torque, held out; error histogram"),
}


def render(
    kind: str, runs: list[Path], out: Path, fmt: str, y: str, scenario: str | None
) -> list[Path]:
    if kind not in KINDS:
        raise GcpoError(f"plot: unknown kind '{kind}': expected one of {list(KINDS)}")
    if fmt not in FORMATS:
        raise GcpoError(f"plot: --format '{fmt}': expected one of {list(FORMATS)}")
    for run in runs:
        if not run.is_dir():
            raise GcpoError(f"plot: '{run}' is not a directory (a 'gcpo {KINDS[kind][0]}' run)")
    if kind in ("kde", "scatter"):
        draw = joints.kde if kind == "kde" else joints.scatter
        return draw(runs, out, fmt, scenario or "constraints")
    if kind == "tracking":
        return evaluation.tracking(runs, out, fmt, scenario or "tracking")
    if kind == "torque":
        return evaluation.torque(runs, out, fmt, scenario or "constraints")
    if kind == "curves":
        return training.curves(runs, out, fmt, y)
    if kind == "sims":
        return training.sims(runs, out, fmt)
    return actuator.actuator(runs, out, fmt)
