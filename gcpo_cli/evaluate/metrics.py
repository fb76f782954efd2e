"""What an evaluation measures, as plain functions over per-step arrays (T, N, ...).

The constraint figures follow the paper's "Constraint following": the share of counted control
steps at which each κ (hard) term is violated, by the one definition of
:mod:`gcpo_cli.env.violations` (the step's κ cost C_i > 0, against the κ limits of the run's
config: 15 rad/s and 300 rad/s^2 in the paper's). A step counts once however many of the 12
joints exceed the limit. How often the η (termination) limits of joint speed and acceleration
are passed is reported beside them as ``eta_pct_*``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gcpo_cli.env.settings import KAPPA_NAMES, Constraints
from gcpo_cli.env.violations import ETA_JOINT_TERMS, eta_exceeded, kappa_violated
from gcpo_cli.evaluate.runner import EpisodeBatch
from gcpo_cli.evaluate.scenario import Scenario
from gcpo_cli.robot import JOINT_NAMES

LEGS = ("LF", "RF", "LH", "RH")


def _percent(flags: np.ndarray, mask: np.ndarray) -> float:
    return float(100.0 * flags[mask].mean()) if mask.any() else float("nan")


def rms(error: np.ndarray, mask: np.ndarray) -> float:
    return float(np.sqrt(np.mean(error[mask] ** 2))) if mask.any() else float("nan")


def min_stance_legs(contacts: np.ndarray, mask: np.ndarray) -> int | None:
    return int(contacts.sum(axis=-1)[mask].min()) if mask.any() else None


def torque_by_velocity(
    forward: np.ndarray, summed_torque: np.ndarray, width: float
) -> pd.DataFrame:
    """Summed |tau| (mean, std, count) in bins of measured forward velocity (paper Fig. torque)."""
    bins = np.floor(forward / width).astype(int)
    frame = pd.DataFrame({"bin": bins, "torque": summed_torque})
    stats = frame.groupby("bin")["torque"].agg(["mean", "std", "count"]).reset_index()
    return pd.DataFrame(
        {
            "forward_velocity_lo": (stats["bin"] * width).round(9),
            "forward_velocity_hi": ((stats["bin"] + 1) * width).round(9),
            "steps": stats["count"],
            "summed_torque_mean_nm": stats["mean"],
            "summed_torque_std_nm": stats["std"].fillna(0.0),
        }
    )


def _derived(steps: dict, constraints: Constraints) -> dict:
    """Per-step figures (T, N) that every mask reuses."""
    return {
        "error": steps["twist"] - steps["command"],
        "forward": steps["twist"][..., 0],
        "kappa": kappa_violated(steps["costs"]),  # (T, N, 5)
        "eta": eta_exceeded(steps["qd"], steps["qdd"], constraints),
        "contacts": steps["contacts"],
        "torque": np.abs(steps["torque"]).sum(-1),
    }


def _stats(d: dict, mask: np.ndarray, counted: np.ndarray) -> dict:
    """Tracking figures over the masked steps; contacts and violations over ``counted``."""
    err = d["error"]
    return {
        "rms_forward": rms(err[..., 0], mask),
        "rms_lateral": rms(err[..., 1], mask),
        "rms_yaw_rate": rms(err[..., 2], mask),
        "mean_forward": float(d["forward"][mask].mean()) if mask.any() else np.nan,
        **{
            f"violation_pct_{name}": _percent(d["kappa"][..., j], counted)
            for j, name in enumerate(KAPPA_NAMES)
        },
        **{f"eta_pct_{name}": _percent(d["eta"][name], counted) for name in ETA_JOINT_TERMS},
        "min_stance_legs": min_stance_legs(d["contacts"], counted),
        "two_feet_pct": _percent(d["contacts"].sum(-1) >= 2, counted),
        "summed_torque_mean_nm": float(d["torque"][mask].mean()) if mask.any() else np.nan,
    }


def non_finite_episodes(steps: dict) -> np.ndarray:
    """(T, N) bool: the steps of every episode in which a measurement was NaN/Inf. Such an
    episode is reported (``non_finite``) and left out of every average, never averaged in."""
    bad_step = np.zeros(steps["episode"].shape, dtype=bool)
    for key in ("twist", "q", "qd", "qdd", "torque", "costs"):
        values = steps[key]
        bad_step |= ~np.isfinite(values).reshape(*bad_step.shape, -1).all(-1)
    bad = np.zeros_like(bad_step)
    for i in np.flatnonzero(bad_step.any(axis=0)):
        for e in np.unique(steps["episode"][bad_step[:, i], i]):
            bad[:, i] |= steps["episode"][:, i] == e
    return bad


def tables(
    batch: EpisodeBatch, scenario: Scenario, constraints: Constraints, settle: int, spawn: int
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(per-episode rows, per-(variant, segment) rows, per-variant rows) of one batch."""
    s = batch.steps
    dt = batch.dt
    d = _derived(s, constraints)
    bad = non_finite_episodes(s)
    counted_all = s["since_spawn"] >= spawn
    episodes = []
    for i in range(s["episode"].shape[1]):
        for e in np.unique(s["episode"][:, i]):
            mask = np.zeros_like(counted_all)
            mask[:, i] = s["episode"][:, i] == e
            first = int(np.flatnonzero(mask[:, i])[0])
            fell = bool(s["fell"][mask].any())
            episodes.append(
                {
                    "variant": int(batch.variant[i]),
                    "replica": int(batch.replica[i]),
                    "env": i,
                    "episode": int(e),
                    "start_s": first * dt,
                    "steps": int(mask.sum()),
                    "duration_s": float(mask.sum() * dt),
                    "fell": fell,
                    "non_finite": bool(bad[mask].any()),
                    **_stats(d, mask, mask & counted_all),
                }
            )
    summary = []
    for v in np.unique(batch.variant):
        cols = batch.variant == v
        for k, seg in enumerate(scenario.segments):
            mask = np.zeros_like(counted_all)
            mask[:, cols] = s["segment"][:, cols] == k
            dropped = _count_episodes(s["episode"], mask & bad)
            mask &= ~bad
            settled = mask & (s["t"] >= settle)
            fell_in = s["fell"][:, cols] & mask[:, cols]
            summary.append(
                {
                    "variant": int(v),
                    "segment": k,
                    "command_forward": seg.command[0],
                    "command_lateral": seg.command[1],
                    "command_yaw_rate": seg.command[2],
                    "duration_s": seg.steps * dt,
                    "episodes": int(cols.sum()),
                    "falls": int(fell_in.sum()),
                    "survived": int((~fell_in.any(axis=0)).sum()),
                    "non_finite_episodes": dropped,
                    **_stats(d, mask, mask & counted_all),
                    "rms_forward_settled": rms(d["error"][..., 0], settled),
                }
            )
    overall = []
    for v in np.unique(batch.variant):
        mask = np.zeros_like(counted_all)
        mask[:, batch.variant == v] = True
        dropped = _count_episodes(s["episode"], mask & bad)
        mask &= ~bad
        overall.append(
            {
                "variant": int(v),
                "episodes": int((batch.variant == v).sum()),
                "falls": int(s["fell"][mask].sum()),
                "survived": int((~s["fell"][:, batch.variant == v].any(axis=0)).sum()),
                "non_finite_episodes": dropped,
                **_stats(d, mask, mask & counted_all),
            }
        )
    return pd.DataFrame(episodes), pd.DataFrame(summary), pd.DataFrame(overall)


def _count_episodes(episode: np.ndarray, mask: np.ndarray) -> int:
    return len({(i, e) for i in range(episode.shape[1]) for e in np.unique(episode[mask[:, i], i])})


def trace(batch: EpisodeBatch, keep: np.ndarray) -> pd.DataFrame:
    """The per-step trace of the instances ``keep`` (bool (N,)), one row per instance-step."""
    s = batch.steps
    idx = np.flatnonzero(keep)
    T = s["t"].shape[0]
    step = np.repeat(np.arange(T), len(idx))

    def flat(key: str) -> np.ndarray:
        a = s[key][:, idx]
        return a.reshape(T * len(idx), *a.shape[2:])

    cols: dict[str, np.ndarray] = {
        "variant": np.tile(batch.variant[idx], T),
        "env": np.tile(idx, T),
        "episode": flat("episode"),
        "step": step,
        "time_s": step * batch.dt,
        "segment": flat("segment"),
    }
    for j, axis in enumerate(("forward", "lateral", "yaw_rate")):
        cols[f"command_{axis}"] = flat("command")[:, j].astype(np.float32)
    for j, name in enumerate(("base_forward_velocity", "base_lateral_velocity", "base_yaw_rate")):
        cols[name] = flat("twist")[:, j].astype(np.float32)
    for key, prefix in (("q", "q"), ("qd", "qd"), ("qdd", "qdd"), ("torque", "tau")):
        values = flat(key).astype(np.float32)
        for j, joint in enumerate(JOINT_NAMES):
            cols[f"{prefix}_{joint}"] = values[:, j]
    contacts = flat("contacts")
    for j, leg in enumerate(LEGS):
        cols[f"contact_{leg}"] = contacts[:, j].astype(bool)
    costs = flat("costs").astype(np.float32)
    for j, name in enumerate(KAPPA_NAMES):
        cols[f"cost_{name}"] = costs[:, j]
    cols["delay_steps"] = flat("delay_steps").astype(np.int16)
    cols["pushing"] = flat("pushing").astype(bool)
    cols["fell"] = flat("fell").astype(bool)
    return pd.DataFrame(cols)


def trace_columns() -> list[str]:
    """The documented columns of ``traces.parquet`` (after ``agent`` and ``scenario``)."""
    names = ["variant", "env", "episode", "step", "time_s", "segment"]
    names += [f"command_{a}" for a in ("forward", "lateral", "yaw_rate")]
    names += ["base_forward_velocity", "base_lateral_velocity", "base_yaw_rate"]
    for prefix in ("q", "qd", "qdd", "tau"):
        names += [f"{prefix}_{j}" for j in JOINT_NAMES]
    names += [f"contact_{leg}" for leg in LEGS]
    names += [f"cost_{n}" for n in KAPPA_NAMES]
    return [*names, "delay_steps", "pushing", "fell"]
