"""Evaluate runs as the paper shows them: tracking over time and per command, torque by speed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from gcpo_cli.plot import sources
from gcpo_cli.plot.figure import colour, save, styled

AXES = (  # command column, measured column, label
    ("command_forward", "base_forward_velocity", "forward velocity (m/s)"),
    ("command_lateral", "base_lateral_velocity", "lateral velocity (m/s)"),
    ("command_yaw_rate", "base_yaw_rate", "yaw rate (rad/s)"),
)


def segment_errors(frame: pd.DataFrame) -> pd.DataFrame:
    """RMS error of each traced episode in each command segment, on the axis the command
    moves (forward when it stands still): columns segment, command, rms."""
    rows = []
    for (segment, _, _), g in frame.groupby(["segment", "env", "episode"]):
        command = g[[a[0] for a in AXES]].iloc[0].to_numpy(dtype=float)
        axis = int(np.argmax(np.abs(command))) if np.any(command) else 0
        err = g[AXES[axis][1]].to_numpy() - g[AXES[axis][0]].to_numpy()
        text = ", ".join(f"{v:g}" for v in command)
        rows.append({"segment": segment, "command": text, "rms": float(np.sqrt(np.mean(err**2)))})
    return pd.DataFrame(rows)


def tracking(runs: list[Path], out: Path, fmt: str, scenario: str = "tracking") -> list[Path]:
    """Commanded vs measured twist over time (mean and +-1 std over the traced episodes), and
    the RMS error per command (mean and std over episodes), each agent of each run."""
    import matplotlib.pyplot as plt

    agents = [a for run in runs for a in sources.evaluate_agents(run)]
    meta = {"kind": "tracking", "scenario": scenario, "agents": []}
    with styled():
        fig = plt.figure(figsize=(9, 7.5))
        grid = fig.add_gridspec(4, 1, height_ratios=[1, 1, 1, 1.2], hspace=0.45)
        twist = [fig.add_subplot(grid[i]) for i in range(3)]
        bars = fig.add_subplot(grid[3])
        for index, agent in enumerate(agents):
            frame = sources.traces(agent, scenario)
            c = colour(agent.key, index)
            by_time = frame.groupby("time_s")
            entry = {"run": str(agent.run), "agent": agent.agent, "label": agent.label}
            for ax, (cmd, measured, label) in zip(twist, AXES, strict=True):
                mean, std = by_time[measured].mean(), by_time[measured].std().fillna(0.0)
                ax.fill_between(mean.index, mean - std, mean + std, color=c, alpha=0.2, lw=0)
                ax.plot(mean.index, mean, color=c, label=agent.label)
                if index == 0:
                    ax.plot(mean.index, by_time[cmd].first(), "k--", lw=0.8, label="command")
                ax.set_ylabel(label)
            errors = segment_errors(frame)
            per = errors.groupby(["segment", "command"], sort=True)["rms"].agg(["mean", "std"])
            per = per.reset_index().fillna({"std": 0.0})
            width = 0.8 / len(agents)
            x = np.arange(len(per)) + index * width
            bars.bar(x, per["mean"], width, yerr=per["std"], color=c, capsize=2, label=agent.label)
            bars.set_xticks(np.arange(len(per)) + 0.4 - width / 2, per["command"], fontsize=7)
            entry["rms_per_command"] = per.to_dict("records")
            meta["agents"].append(entry)
        twist[-1].set_xlabel("time (s)")
        twist[0].legend(ncol=len(agents) + 1, loc="lower left", bbox_to_anchor=(0, 1.02))
        bars.set(
            xlabel="command (forward m/s, lateral m/s, yaw rad/s)",
            ylabel="RMS tracking error (m/s; yaw: rad/s)",
        )
        return save(fig, out, "tracking", fmt, meta)


def torque(runs: list[Path], out: Path, fmt: str, scenario: str = "constraints") -> list[Path]:
    """Summed joint-torque magnitude against measured forward velocity, mean +-1 std per bin."""
    import matplotlib.pyplot as plt

    meta = {"kind": "torque", "scenario": scenario, "agents": []}
    with styled():
        fig, ax = plt.subplots()
        for index, agent in enumerate(a for run in runs for a in sources.evaluate_agents(run)):
            bins = sources.table(agent, scenario, "torque_by_velocity.csv")
            centre = (bins["forward_velocity_lo"] + bins["forward_velocity_hi"]) / 2
            mean, std = bins["summed_torque_mean_nm"], bins["summed_torque_std_nm"].fillna(0.0)
            c = colour(agent.key, index)
            ax.fill_between(centre, mean - std, mean + std, color=c, alpha=0.2, lw=0)
            ax.plot(centre, mean, color=c, marker="o", ms=3, label=agent.label)
            meta["agents"].append(
                {
                    "run": str(agent.run),
                    "agent": agent.agent,
                    "label": agent.label,
                    "bins": bins.to_dict("records"),
                }
            )
        ax.set(xlabel="measured forward velocity (m/s)", ylabel="summed joint torque Σ|τ| (N m)")
        ax.legend()
        return save(fig, out, "torque", fmt, meta)
