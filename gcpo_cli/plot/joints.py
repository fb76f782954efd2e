"""Joint velocity and acceleration against measured forward velocity, per joint (paper's
constraint-following figures): kernel density estimates and scatter plots with the limits.

The data are an evaluate run's step traces (default the ``constraints`` scenario, 5 minutes
over 0-0.8 m/s), steps of fallen robots left out. The KDE is scipy's Gaussian KDE with Scott's
rule (factor n^(-1/6) in two dimensions) on at most ``KDE_SAMPLES`` steps drawn without
replacement (seeded), so that evaluating it stays fast; the factor, the kernel covariance and n
go to the figure's JSON. The violating share printed on a scatter panel is over every step.

The KDE's y-axis spans the bulk, not the outliers: ±max(2 × κ limit, the ``BULK_PERCENTILE``-th
percentile of |value| over every run and joint). Touchdown spikes reach ±4,000 rad/s², and an
axis (and a Scott bandwidth) sized to them flattens every density to a line at zero, hiding how
much mass lies near the limit, which is what the figure is for. The KDE is fitted on the sampled
steps inside that range, and each panel prints the share of steps outside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import gaussian_kde

from gcpo_cli.plot import sources
from gcpo_cli.plot.figure import colour, save, styled
from gcpo_cli.robot import JOINT_NAMES

KDE_SAMPLES = 4000
BULK_PERCENTILE = 99.0  # of |value|: the KDE's y-range (at least twice the κ limit)
SCATTER_POINTS = 20000  # drawn per run and panel; the printed share uses every step
QUANTITIES = {  # trace column prefix, axis label, kappa limit key in the run's config
    "velocity": ("qd", "joint velocity (rad/s)", "joint_speed"),
    "acceleration": ("qdd", "joint acceleration (rad/s²)", "joint_acceleration"),
}


def _panels():
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 4, figsize=(10, 6.5), sharex=True, sharey=True)
    for k, name in enumerate(JOINT_NAMES):
        ax = axes[k % 3, k // 3]  # rows HAA, HFE, KFE; columns LF, RF, LH, RH
        ax.set_title(name)
    for ax in axes[-1]:
        ax.set_xlabel("forward base velocity (m/s)")
    return fig, axes


def _finish(fig, axes, label: str, n_runs: int, title: str) -> None:
    for ax in axes[:, 0]:
        ax.set_ylabel(label)
    fig.legend(loc="upper center", ncol=n_runs, bbox_to_anchor=(0.5, 1.02))
    fig.suptitle(title, y=1.06)


def _corner(ax, index: int, text: str, colour) -> None:
    """A run's figure in the panel's lower left corner, one line per run."""
    ax.text(
        0.02,
        0.04 + 0.09 * index,
        text,
        transform=ax.transAxes,
        color=colour,
        fontsize=7,
        va="bottom",
    )


def _axis(axes, k: int):
    return axes[k % 3, k // 3]


def _data(runs: list[Path], scenario: str) -> list[tuple[sources.AgentRun, pd.DataFrame, dict]]:
    out = []
    for run in runs:
        agents = sources.evaluate_agents(run)
        limits = sources.config(run)["constraints"]["kappa"]
        for agent in agents:
            frame = sources.traces(agent, scenario)
            out.append((agent, frame[~frame["fell"].astype(bool)], limits))
    return out


def violating_share(values: np.ndarray, limit: float) -> float:
    """Percentage of samples with |value| above ``limit``."""
    return float(100.0 * np.mean(np.abs(values) > limit)) if len(values) else float("nan")


def bulk_range(frames: list[pd.DataFrame], prefix: str, limit: float) -> float:
    """Half-height of the KDE's y-axis: the bulk of |value| over every run and joint, and at
    least twice the limit so that the limit lines and what lies beyond them show."""
    values = np.concatenate(
        [np.abs(f[f"{prefix}_{j}"].to_numpy()) for f in frames for j in JOINT_NAMES]
    )
    bulk = float(np.percentile(values, BULK_PERCENTILE)) if len(values) else 0.0
    return max(2.0 * limit, bulk)


def kde(runs: list[Path], out: Path, fmt: str, scenario: str, seed: int = 0) -> list[Path]:
    written, data = [], _data(runs, scenario)
    for quantity, (prefix, label, limit_key) in QUANTITIES.items():
        limit = float(data[0][2][limit_key]["limit"])
        span = bulk_range([frame for _, frame, _ in data], prefix, limit)
        meta = {"kind": "kde", "quantity": quantity, "scenario": scenario, "runs": []}
        meta.update(y_range=[-span, span], bulk_percentile=BULK_PERCENTILE)
        with styled():
            fig, axes = _panels()
            for index, (agent, frame, _) in enumerate(data):
                rng = np.random.default_rng(seed)
                pick = rng.choice(len(frame), min(KDE_SAMPLES, len(frame)), replace=False)
                sample = frame.iloc[np.sort(pick)]
                entry = {
                    "run": str(agent.run),
                    "agent": agent.agent,
                    "label": agent.label,
                    "steps": len(frame),
                    "kde_samples": len(sample),
                    "joints": {},
                }
                c = colour(agent.key, index)
                for k, joint in enumerate(JOINT_NAMES):
                    outside = float(100.0 * np.mean(np.abs(frame[f"{prefix}_{joint}"]) > span))
                    xy = np.vstack([sample["base_forward_velocity"], sample[f"{prefix}_{joint}"]])
                    xy = xy[:, np.abs(xy[1]) <= span]
                    est = gaussian_kde(xy, bw_method="scott")
                    lo, hi = xy[0].min(), xy[0].max()
                    pad = 0.1 * (hi - lo) + 1e-6
                    gx, gy = np.meshgrid(
                        np.linspace(lo - pad, hi + pad, 60), np.linspace(-span, span, 80)
                    )
                    dens = est(np.vstack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
                    ax = _axis(axes, k)
                    ax.contour(
                        gx,
                        gy,
                        dens / dens.max(),
                        levels=[0.05, 0.25, 0.5, 0.75],
                        colors=c,
                        linewidths=0.8,
                    )
                    _corner(ax, index, f"{outside:.2g} % outside", c)
                    entry["joints"][joint] = {
                        "scott_factor": float(est.factor),
                        "kernel_covariance": est.covariance.tolist(),
                        "n": int(est.n),
                        "outside_range_pct": outside,
                    }
                axes[0, 0].plot([], [], color=c, label=agent.label)
                meta["runs"].append(entry)
            for k in range(12):
                _axis(axes, k).axhline(limit, color="k", lw=0.5, ls=":")
                _axis(axes, k).axhline(-limit, color="k", lw=0.5, ls=":")
            axes[0, 0].set_ylim(-span, span)
            _finish(
                fig,
                axes,
                label,
                len(data),
                f"KDE of {label} vs forward velocity (Scott's rule, fitted inside the axis "
                f"range ±{span:.3g} = max(2 × κ limit, {BULK_PERCENTILE:g}th percentile of "
                "|value|); dotted: κ limit)",
            )
            written += save(fig, out, f"kde_{quantity}", fmt, meta)
    return written


def scatter(runs: list[Path], out: Path, fmt: str, scenario: str, seed: int = 0) -> list[Path]:
    written, data = [], _data(runs, scenario)
    for quantity, (prefix, label, limit_key) in QUANTITIES.items():
        meta = {"kind": "scatter", "quantity": quantity, "scenario": scenario, "runs": []}
        with styled():
            fig, axes = _panels()
            for index, (agent, frame, limits) in enumerate(data):
                limit = float(limits[limit_key]["limit"])
                rng = np.random.default_rng(seed)
                shown = np.sort(rng.choice(len(frame), min(SCATTER_POINTS, len(frame)), False))
                c = colour(agent.key, index)
                entry = {
                    "run": str(agent.run),
                    "agent": agent.agent,
                    "label": agent.label,
                    "limit": limit,
                    "steps": len(frame),
                    "violating_pct": {},
                }
                for k, joint in enumerate(JOINT_NAMES):
                    values = frame[f"{prefix}_{joint}"].to_numpy()
                    share = violating_share(values, limit)
                    entry["violating_pct"][joint] = share
                    ax = _axis(axes, k)
                    ax.scatter(
                        frame["base_forward_velocity"].to_numpy()[shown],
                        values[shown],
                        s=1,
                        color=c,
                        alpha=0.3,
                        rasterized=True,
                    )
                    _corner(ax, index, f"{share:.3g} % > {limit:g}", c)
                    ax.axhline(limit, color="k", lw=0.6, ls="--")
                    ax.axhline(-limit, color="k", lw=0.6, ls="--")
                axes[0, 0].scatter([], [], s=8, color=c, label=agent.label)
                meta["runs"].append(entry)
            _finish(
                fig,
                axes,
                label,
                len(data),
                f"{label} vs forward velocity (dashed: hard-constraint limit)",
            )
            written += save(fig, out, f"scatter_{quantity}", fmt, meta)
    return written
