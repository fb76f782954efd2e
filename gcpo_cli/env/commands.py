"""Command schedules: constant velocity commands, one segment after another, as gen-reference
records the trot over them and evaluate runs its scenarios through them (one type, one parser,
so that a schedule means the same in both)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gcpo_cli.errors import require


@dataclass(frozen=True)
class Segment:
    command: np.ndarray  # (3,) forward, lateral, yaw rate
    steps: int  # control steps
    restart: bool  # from a fresh stance (a new episode in every environment)


def parse_schedule(
    entries: Sequence[Mapping], key: str, dt: float, restart: bool = False, scale: float = 1.0
) -> list[Segment]:
    """``entries`` ({command, duration_s, restart}) as segments of control steps of ``dt``, the
    durations times ``scale``; ``restart`` is the default of an entry's own."""
    out = []
    for k, entry in enumerate(entries):
        at = f"{key}[{k}]"
        command = list(entry["command"])
        require(len(command) == 3, f"{at}.command", command, "[forward, lateral, yaw_rate]")
        duration = entry["duration_s"]
        ok = isinstance(duration, int | float) and duration > 0
        require(ok, f"{at}.duration_s", duration, "a duration > 0 s")
        again = entry.get("restart", restart)
        require(isinstance(again, bool), f"{at}.restart", again, "true or false")
        steps = max(1, int(round(float(duration) * scale / dt)))
        out.append(Segment(np.asarray(command, dtype=float), steps, again))
    return out
