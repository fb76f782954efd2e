"""The figures each scenario is quoted by, and the table that sets agents and the paper side by
side (``scenario=all``)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
from rich import box
from rich.table import Table

from gcpo_cli.env.settings import KAPPA_NAMES
from gcpo_cli.env.violations import ETA_JOINT_TERMS
from gcpo_cli.errors import require
from gcpo_cli.evaluate.scenario import Perturbation, Scenario

FORWARD = (0.5, 0.0, 0.0)  # the paper's protocol: 0.5 m/s forward for 10 s


def _matches(frame: pd.DataFrame, fields: dict) -> pd.Series:
    ok = pd.Series(True, index=frame.index)
    for key, value in fields.items():
        ok &= frame[key] == value
    return ok


def _segment(scenario: Scenario) -> int:
    for k, seg in enumerate(scenario.segments):
        if tuple(seg.command) == FORWARD:
            return k
    return 0


def headline(scenario: Scenario, summary: pd.DataFrame, variants: pd.DataFrame) -> dict:
    """Metric name -> value for the combined table (``None`` where not measurable); with the
    count of episodes left out for NaN/Inf measurements whenever there are any."""
    out = _headline(scenario, summary, variants)
    dropped = int(variants["non_finite_episodes"].sum())
    if dropped:
        out["non_finite_episodes"] = dropped
    return out


def _headline(scenario: Scenario, summary: pd.DataFrame, variants: pd.DataFrame) -> dict:
    out = FIGURES[scenario.figures](scenario, summary, variants)
    for key in scenario.max_survived:
        out[f"max_survived_{key}"] = max_survived(variants, key)
    return out


def _chosen(scenario: Scenario, variants: pd.DataFrame) -> pd.Series:
    """The variants at the scenario's headline grid point; all of them when the command line
    replaced that point."""
    chosen = _matches(variants, scenario.headline)
    return chosen if chosen.any() else pd.Series(True, index=variants.index)


def _per_command(scenario: Scenario, summary: pd.DataFrame, variants: pd.DataFrame) -> dict:
    """Each command segment's RMS error on its own axis, the falls, the pooled contact and
    violation rates (a schedule of several commands)."""
    out: dict[str, float | None] = {}
    for k, seg in enumerate(scenario.segments):
        row = summary[summary["segment"] == k].iloc[0]
        axis = int(np.argmax(np.abs(seg.command))) if np.any(seg.command) else 0
        name = ("rms_forward", "rms_lateral", "rms_yaw_rate")[axis]
        out[f"{name} @ {', '.join(f'{c:g}' for c in seg.command)}"] = float(row[name])
    out["falls"] = int(variants["falls"].sum())
    pooled = variants.iloc[0]
    for key in ("two_feet_pct", *(f"violation_pct_{n}" for n in KAPPA_NAMES)):
        out[key] = float(pooled[key])
    return out


def _constraints(scenario: Scenario, summary: pd.DataFrame, variants: pd.DataFrame) -> dict:
    """The violation and eta rates, the fewest stance legs, the summed torque and the falls."""
    out: dict[str, float | None] = {}
    pooled = variants.iloc[0]
    keys = [f"violation_pct_{n}" for n in KAPPA_NAMES]
    keys += [f"eta_pct_{n}" for n in ETA_JOINT_TERMS]
    for key in (*keys, "min_stance_legs", "summed_torque_mean_nm"):
        out[key] = pooled[key]
    out["falls"] = int(variants["falls"].sum())
    return out


def _push(scenario: Scenario, summary: pd.DataFrame, variants: pd.DataFrame) -> dict:
    """The survival rate at the headline push, and how many force x duration cells every
    episode survived."""
    picked = variants[_chosen(scenario, variants)]
    cells = variants.groupby(["push_n", "push_s"])[["survived", "episodes"]].sum()
    return {
        "survival_100n_1s": float(picked["survived"].sum() / picked["episodes"].sum()),
        "cells_all_survived": f"{int((cells.survived == cells.episodes).sum())}/{len(cells)}",
    }


def _forward(scenario: Scenario, summary: pd.DataFrame, variants: pd.DataFrame) -> dict:
    """The forward RMS error at the paper's 0.5 m/s segment and the falls, at the headline grid
    point."""
    chosen = _chosen(scenario, variants)
    ids = variants.loc[chosen, "variant"]
    rows = summary[(summary["segment"] == _segment(scenario)) & summary["variant"].isin(ids)]
    return {
        "rms_forward": float(rows["rms_forward"].iloc[0]),
        "falls": int(variants.loc[chosen, "falls"].sum()),
    }


# how a scenario's figures are chosen: the ``figures`` key of conf/scenario/<name>.yaml
FIGURES = {
    "forward": _forward,
    "per_command": _per_command,
    "constraints": _constraints,
    "push": _push,
}


def check(scenario: Scenario) -> None:
    """Its ``figures`` and ``max_survived`` name what exists."""
    key = f"scenarios.{scenario.name}"
    figures = scenario.figures
    require(figures in FIGURES, f"{key}.figures", figures, f"one of {list(FIGURES)}")
    fields = [f.name for f in dataclasses.fields(Perturbation)]
    bad = [k for k in scenario.max_survived if k not in fields]
    require(not bad, f"{key}.max_survived", bad, f"grid keys among {fields}")


def max_survived(variants: pd.DataFrame, key: str) -> float | None:
    """The largest value of ``key`` up to which every variant ran without a fall."""
    best = None
    for value, group in variants.sort_values(key).groupby(key, sort=True):
        if group["falls"].sum() > 0:
            break
        best = float(value)
    return best


def push_survival(variants: pd.DataFrame) -> pd.DataFrame:
    """Survival rate per force (rows) and duration (columns), over directions and repeats."""
    cells = variants.groupby(["push_n", "push_s"])[["survived", "episodes"]].sum()
    rate = (cells["survived"] / cells["episodes"]).rename("survival").reset_index()
    return rate.pivot(index="push_n", columns="push_s", values="survival")


def fmt(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def combined(results: dict[str, dict[str, dict]], scenarios: dict[str, Scenario]) -> pd.DataFrame:
    """One row per (scenario, metric): a column per agent, then the paper's figure."""
    agents = list(results)
    rows = []
    for name, scenario in scenarios.items():
        metrics: list[str] = []
        for agent in agents:
            metrics += [m for m in results[agent].get(name, {}) if m not in metrics]
        for metric in metrics:
            row = {"scenario": name, "title": scenario.title, "metric": metric}
            for agent in agents:
                row[agent] = results[agent].get(name, {}).get(metric)
            key = metric.split(" @ ")[0]
            row["paper"] = scenario.paper.get(key, "-")
            rows.append(row)
    return pd.DataFrame(rows)


def rich_table(frame: pd.DataFrame, title: str, caption: str | None = None) -> Table:
    table = Table(title=title, caption=caption)
    for col in frame.columns:
        text = col in ("scenario", "title", "metric", "variant", "command")
        table.add_column(str(col), justify="left" if text else "right", overflow="fold")
    for _, row in frame.iterrows():
        table.add_row(*(fmt(v) for v in row.tolist()))
    return table


def narrow_table(frame: pd.DataFrame, title: str, caption: str | None = None) -> Table:
    """``frame`` (values formatted already) without vertical rules or edge padding: the
    per-scenario tables of ``evaluate`` fit 80 columns this way."""
    table = Table(title=title, caption=caption, box=box.SIMPLE_HEAD, pad_edge=False)
    for col in frame.columns:
        table.add_column(str(col), justify="left" if col == "variant" else "right")
    for _, row in frame.iterrows():
        table.add_row(*(fmt(v) for v in row.tolist()))
    return table


def markdown(frame: pd.DataFrame) -> str:
    header = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "---|" * len(frame.columns)
    body = ["| " + " | ".join(fmt(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body]) + "\n"
