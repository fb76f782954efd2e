"""Reward curves of training runs, and the simulator comparison's curves and time bars."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gcpo_cli.errors import GcpoError
from gcpo_cli.plot import sources
from gcpo_cli.plot.figure import CYCLE, colour, save, styled

Y_LABELS = {
    "eval_rms_forward_max": "worst settled forward RMS, evaluation (m/s)",
    "eval_kappa_joint_acceleration_pct": "κ |q̈| > 300 rad/s², evaluation (% steps)",
    "discounted_return": "average discounted episodic reward",
    "reward_mean": "mean reward per step",
}


def _metrics(run: Path, y: str) -> tuple[pd.DataFrame, dict]:
    cfg = sources.config(run)
    if cfg.get("stage") != "train":
        raise GcpoError(f"plot curves: '{run}' is not a train run directory (from 'gcpo train')")
    frame = pd.read_csv(sources.need(run / "metrics.csv", "gcpo train", "metrics.csv"))
    frame = frame[frame["kind"] != "guided"]  # guided updates collect no rollout
    if y not in frame.columns:
        numeric = sorted(c for c in frame.columns if pd.api.types.is_numeric_dtype(frame[c]))
        raise GcpoError(
            f"plot curves: '{run}/metrics.csv' has no column '{y}': --y one of {numeric}"
        )
    # sparse columns (eval_*: every train.eval.every iterations) are drawn at their rows only;
    # an infinite value (an evaluation with a fall scores inf) is left out too
    frame = frame[np.isfinite(frame[y].to_numpy(dtype=float))]
    return frame, cfg


def curves(runs: list[Path], out: Path, fmt: str, y: str = "discounted_return") -> list[Path]:
    """``y`` against environment steps; runs differing only in their seed (a multirun sweep)
    become one mean line with a band of +-1 standard deviation over the seeds."""
    by_config: dict[str, list[tuple[Path, pd.DataFrame]]] = {}
    names: dict[str, str] = {}
    for run in runs:
        frame, cfg = _metrics(run, y)
        rest = json.dumps(
            {k: v for k, v in cfg.items() if k != "seed"}, sort_keys=True, default=str
        )
        by_config.setdefault(rest, []).append((run, frame))
        names[rest] = f"{cfg['algo']['name']} ({cfg['sim']['backend']})"
    groups, taken = {}, {}
    for rest, members in by_config.items():  # same algorithm and simulator, other settings
        taken[names[rest]] = taken.get(names[rest], 0) + 1
        suffix = "" if taken[names[rest]] == 1 else f" #{taken[names[rest]]}"
        groups[names[rest] + suffix] = members
    meta = {"kind": "curves", "y": y, "series": []}
    with styled():
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots()
        for index, (key, members) in enumerate(groups.items()):
            c = colour(key, index)
            if len(members) == 1:
                run, frame = members[0]
                x, mean, std = frame["env_steps"].to_numpy(), frame[y].to_numpy(), None
                label = sources.train_label(sources.config(run))
            else:
                end = min(f["env_steps"].max() for _, f in members)
                x = np.unique(np.concatenate([f["env_steps"] for _, f in members]))
                x = x[x <= end]
                stack = np.array([np.interp(x, f["env_steps"], f[y]) for _, f in members])
                mean, std = stack.mean(axis=0), stack.std(axis=0)
                label = f"{key}, {len(members)} seeds"
                ax.fill_between(x, mean - std, mean + std, color=c, alpha=0.2, lw=0)
            ax.plot(x, mean, color=c, label=label, marker="." if y.startswith("eval_") else None)
            meta["series"].append(
                {
                    "label": label,
                    "runs": [str(r) for r, _ in members],
                    "env_steps": x.tolist(),
                    "mean": mean.tolist(),
                    "std": None if std is None else std.tolist(),
                }
            )
        ax.set(xlabel="environment steps", ylabel=Y_LABELS.get(y, y))
        ax.legend()
        return save(fig, out, f"curves_{y}", fmt, meta)


def sims(runs: list[Path], out: Path, fmt: str) -> list[Path]:
    """The compare-sims reward curves (simulators; actuator models) and training-time bars."""
    import matplotlib.pyplot as plt

    meta = {"kind": "sims", "runs": [str(r) for r in runs], "curves": [], "bars": []}
    with styled():
        fig, (ax_sim, ax_act, ax_bar) = plt.subplots(1, 3, figsize=(11, 3.6))
        bars: list[tuple[str, float, str]] = []
        for run in runs:
            cfg = sources.config(run)
            frame = pd.read_csv(sources.need(run / "curves.csv", "gcpo compare-sims", "curves.csv"))
            summary = json.loads(
                sources.need(run / "summary.json", "gcpo compare-sims", "summary.json").read_text()
            )
            table_act = cfg["compare"]["sims_table_actuator"]
            prefix = f"{run.name}: " if len(runs) > 1 else ""
            sims_seen = list(dict.fromkeys(frame["sim"]))
            acts_seen = list(dict.fromkeys(frame["actuator"]))
            for (sim, act), g in frame.groupby(["sim", "actuator"], sort=False):
                x, y = g["env_steps"], g["discounted_return"]
                if act == table_act:
                    ax_sim.plot(
                        x,
                        y,
                        marker="o",
                        ms=3,
                        label=f"{prefix}{sim}",
                        color=CYCLE[sims_seen.index(sim) % len(CYCLE)],
                    )
                ax_act.plot(
                    x,
                    y,
                    ["-", "--", ":"][sims_seen.index(sim) % 3],
                    marker="o",
                    ms=3,
                    color=CYCLE[acts_seen.index(act) % len(CYCLE)],
                    label=f"{prefix}{act} ({sim})",
                )
                meta["curves"].append(
                    {
                        "sim": sim,
                        "actuator": act,
                        "env_steps": x.tolist(),
                        "discounted_return": y.tolist(),
                    }
                )
            for r in summary["runs"]:
                if r["actuator"] == table_act:
                    basis = "measured" if r["time_basis"] == "measured" else "extrapolated"
                    bars.append(
                        (f"{prefix}{r['sim']}\nours,\n{basis}", r["time_paper_steps_s"], "#1f77b4")
                    )
            for name, seconds in summary["paper_training_time_s"].items():
                bars.append((f"{name}\n(paper)", seconds, "#999999"))
        seen = {}
        for label, seconds, c in bars:
            seen.setdefault(label, (seconds, c))
        labels = list(seen)
        ax_bar.bar(
            range(len(labels)), [seen[k][0] for k in labels], color=[seen[k][1] for k in labels]
        )
        ax_bar.set_xticks(range(len(labels)), labels, fontsize=7)
        ax_bar.set(ylabel="training time for 10 M steps (s)")
        meta["bars"] = [{"label": k, "seconds": seen[k][0]} for k in labels]
        ax_sim.set(
            title=f"simulators ({table_act})",
            xlabel="environment steps",
            ylabel="average discounted episodic reward",
        )
        ax_act.set(title="actuator models", xlabel="environment steps")
        for ax in (ax_sim, ax_act):
            ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
        ax_sim.legend(fontsize=7)
        ax_act.legend(fontsize=6, ncol=2, loc="upper left", bbox_to_anchor=(0, -0.2))
        return save(fig, out, "sims", fmt, meta)
