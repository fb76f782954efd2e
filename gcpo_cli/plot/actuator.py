"""The actuator network against the measured torque on held-out data (``fit-actuator``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gcpo_cli.errors import GcpoError
from gcpo_cli.plot import sources
from gcpo_cli.plot.figure import save, styled
from gcpo_cli.robot import JOINT_NAMES

VALIDATION = "validation.parquet"  # written by fit-actuator beside its summary


def validation_frame(joint, block, step, measured, network, ideal_pd) -> pd.DataFrame:
    """The held-out rows as fit-actuator writes them (joint by name, torques in N m)."""
    return pd.DataFrame(
        {
            "joint": np.asarray(JOINT_NAMES)[joint],
            "block": block,
            "step": step,
            "measured_nm": measured,
            "network_nm": network,
            "ideal_pd_nm": ideal_pd,
        }
    )


def shown_joint(frame: pd.DataFrame) -> str:
    """The joint whose trace is drawn: the first knee in the data (the hardest joints), else
    the first joint (a log may hold any subset)."""
    present = [j for j in JOINT_NAMES if j in set(frame["joint"])]
    return next((j for j in present if j.endswith("_KFE")), present[0])


def torque_fit(frame: pd.DataFrame, dt: float, title: str = ""):
    """Measured, network and ideal-PD torque over the busiest held-out block of the shown
    joint; predicted vs measured over all held-out rows; the histogram of both models' errors."""
    import matplotlib.pyplot as plt

    joint = shown_joint(frame)
    with styled():
        fig, (ax, bx, cx) = plt.subplots(
            1, 3, figsize=(12, 3.6), gridspec_kw={"width_ratios": [2, 1, 1]}
        )
        knee = frame[frame["joint"] == joint]
        busiest = knee.groupby("block")["measured_nm"].std().idxmax()
        sel = knee[knee["block"] == busiest]
        t = (sel["step"] - sel["step"].iloc[0]) * dt
        ax.plot(t, sel["measured_nm"], "k", lw=1.5, label="measured")
        ax.plot(t, sel["network_nm"], "C0", lw=1, label="actuator network")
        ax.plot(t, sel["ideal_pd_nm"], "C3--", lw=1, label="ideal PD")
        ax.set(xlabel="time in held-out block (s)", ylabel=f"{joint} torque (N m)", title=title)
        ax.legend()
        shown = frame.iloc[:: max(1, len(frame) // 5000)]
        for column, c, name in (("ideal_pd_nm", "C3", "ideal PD"), ("network_nm", "C0", "network")):
            bx.scatter(
                shown["measured_nm"],
                shown[column],
                s=2,
                c=c,
                alpha=0.3,
                label=name,
                rasterized=True,
            )
        lim = float(np.abs(shown["measured_nm"]).max())
        bx.plot([-lim, lim], [-lim, lim], "k", lw=0.5)
        bx.set(
            xlabel="measured torque (N m)",
            ylabel="predicted torque (N m)",
            title="all joints in the data, held out",
        )
        bx.legend(markerscale=4)
        errors = {
            "network": frame["network_nm"] - frame["measured_nm"],
            "ideal PD": frame["ideal_pd_nm"] - frame["measured_nm"],
        }
        span = float(max(np.percentile(np.abs(e), 99.5) for e in errors.values()))
        edges = np.linspace(-span, span, 61)
        for (name, err), c in zip(errors.items(), ("C0", "C3"), strict=True):
            cx.hist(err, bins=edges, color=c, alpha=0.5, label=name)
        cx.set(xlabel="prediction error (N m)", ylabel="held-out samples", title="error")
        cx.legend()
    rmse = {k: float(np.sqrt(np.mean(e**2))) for k, e in errors.items()}
    numbers = {"rmse_nm": rmse, "joint_shown": joint, "block_shown": int(busiest)}
    return fig, {**numbers, "edges_nm": edges.tolist()}


def actuator(runs: list[Path], out: Path, fmt: str) -> list[Path]:
    written = []
    for index, run in enumerate(runs):
        cfg = sources.config(run)
        if cfg.get("stage") != "fit-actuator":
            raise GcpoError(f"plot actuator: '{run}' is not a fit-actuator run directory")
        frame = pd.read_parquet(
            sources.need(run / VALIDATION, "gcpo fit-actuator", "the held-out torques")
        )
        summary = json.loads(
            sources.need(run / "summary.json", "gcpo fit-actuator", "summary.json").read_text()
        )
        fig, numbers = torque_fit(frame, float(summary["control_dt"]), title=run.name)
        stem = "actuator" if len(runs) == 1 else f"actuator_{index}"
        written += save(fig, out, stem, fmt, {"kind": "actuator", "run": str(run), **numbers})
    return written
