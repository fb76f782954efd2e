"""An experiment's ``report.md``: one table per kind of step, numbers read from the runs' files.

Train steps: budget, wall time, the steps until the forward-tracking threshold is first met
(an iteration with RMS <= threshold and no termination), and the last iteration's figures.
Evaluate steps: every metric of every scenario, one column per step and agent. Compare-sims
steps: their own two tables. Nothing here is typed in by hand.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from gcpo_cli.evaluate.summaries import markdown
from gcpo_cli.reproduce.plan import Plan, StepRun
from gcpo_cli.runs import atomic_write

_TRAIN_FINAL = {
    "reward_mean": "reward/step",
    "discounted_return": "discounted return",
    "tracking_rms_forward": "forward RMS [m/s]",
    "violation_rate_joint_speed": "joint-speed violations",
    "violation_rate_joint_acceleration": "joint-acc. violations",
    "violation_rate_foot_region": "foot-region violations",
    "terminations": "terminations",
}


def steps_to_track(metrics: pd.DataFrame, threshold: float) -> int | None:
    """Environment steps at the first policy iteration that tracks within ``threshold``."""
    ok = metrics[(metrics["tracking_rms_forward"] <= threshold) & (metrics["terminations"] == 0)]
    return int(ok["env_steps"].iloc[0]) if len(ok) else None


def train_table(runs: Sequence[StepRun], threshold: float | None) -> pd.DataFrame:
    rows = []
    for r in runs:
        summary = json.loads((r.run_dir / "summary.json").read_text())
        m = pd.read_csv(r.run_dir / "metrics.csv")
        m = m[m["kind"] != "guided"]
        last = m.iloc[-1]
        row = {
            "step": r.id,
            "algo": summary["algo"],
            "seed": summary["seed"],
            "env steps": int(summary["env_steps"]),
            "wall [s]": round(float(summary["wall_s"]), 1),
        }
        if threshold is not None:
            reached = steps_to_track(m, threshold)
            row[f"steps to forward RMS <= {threshold:g}"] = (
                "not reached" if reached is None else reached
            )
        row.update({label: float(last[key]) for key, label in _TRAIN_FINAL.items()})
        rows.append(row)
    return pd.DataFrame(rows)


def evaluate_table(runs: Sequence[StepRun]) -> pd.DataFrame:
    columns: dict[str, dict[str, object]] = {}
    for r in runs:
        results = json.loads((r.run_dir / "summary.json").read_text())["results"]
        for agent, scenarios in results.items():
            columns[f"{r.id} ({agent})"] = {
                f"{scenario} / {metric}": value
                for scenario, metrics in scenarios.items()
                for metric, value in metrics.items()
            }
    frame = pd.DataFrame(columns)
    frame.index.name = "scenario / metric"
    return frame.reset_index()


def write_report(
    plan: Plan, runs: Sequence[StepRun], figures: Sequence[Sequence[Path]], out: Path, wall: float
) -> Path:
    lines = [f"# {plan.name}", "", plan.about, ""]
    lines += ["| step | stage | run directory | reused | wall [s] |", "|---|---|---|---|---|"]
    lines += [
        f"| {r.id} | {r.stage} | {r.run_dir} | {'yes' if r.reused else 'no'} | {r.wall_s:.0f} |"
        for r in runs
    ]
    lines += [
        "",
        f"This invocation: {wall / 60:.1f} min (stated from scratch: {plan.minutes:g} min).",
        "",
    ]
    by_stage = {s: [r for r in runs if r.stage == s] for s in ("train", "evaluate", "compare-sims")}
    if by_stage["train"]:
        lines += ["## Training", "", markdown(train_table(by_stage["train"], plan.threshold))]
    if by_stage["evaluate"]:
        lines += ["## Evaluation", "", markdown(evaluate_table(by_stage["evaluate"]))]
    for r in by_stage["compare-sims"]:
        for table in ("sims.md", "actuators.md"):
            lines += [f"## {r.id}: {table}", "", (r.run_dir / table).read_text().strip(), ""]
    images = [f for fs in figures for f in fs if f.suffix in (".png", ".svg")]
    if images:
        lines += ["## Figures", ""] + [f"![{f.stem}](plots/{f.name})" for f in images] + [""]
    path = out / "report.md"
    atomic_write(path, lambda p: p.write_text("\n".join(lines)))
    return path
