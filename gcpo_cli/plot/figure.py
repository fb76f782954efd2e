"""Figures in the project's style: colours per algorithm, saving with a traceable sidecar."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display needed, also on a cluster node

import matplotlib.pyplot as plt  # noqa: E402

from gcpo_cli.runs import atomic_write, jsonable  # noqa: E402

STYLE = Path(__file__).with_name("gcpo.mplstyle")
FORMATS = ("png", "pdf", "both")
# One colour per algorithm (and the trot baseline) in every figure; other series cycle.
COLOURS = {"gcpo": "#1f77b4", "cppo": "#ff7f0e", "ppo": "#2ca02c", "trot": "#555555"}
CYCLE = ["#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#d62728"]


def colour(key: str, index: int) -> str:
    """The algorithm's colour when ``key`` starts with one, else the ``index``-th of the cycle."""
    head = key.split()[0].lower() if key else ""
    return COLOURS.get(head, CYCLE[index % len(CYCLE)])


@contextmanager
def styled() -> Iterator[None]:
    with plt.style.context(str(STYLE)):
        yield


def save(fig, out_dir: Path, stem: str, fmt: str, meta: dict[str, Any]) -> list[Path]:
    """``<stem>.png`` and/or ``.pdf`` plus ``<stem>.json`` (sources and plotted numbers)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    suffixes = ("png", "pdf") if fmt == "both" else (fmt,)
    written = []
    for suffix in suffixes:
        path = out_dir / f"{stem}.{suffix}"
        with styled():  # savefig's own settings (dpi, tight box, embedded fonts)
            atomic_write(path, lambda p, s=suffix: fig.savefig(p, format=s))
        written.append(path)
    sidecar = out_dir / f"{stem}.json"
    text = json.dumps(meta, indent=2, default=jsonable) + "\n"
    atomic_write(sidecar, lambda p: p.write_text(text))
    plt.close(fig)
    return [*written, sidecar]
