"""The two tables of the comparison, shaped like the paper's: simulators (rows: measure, columns:
simulator, the paper's figures beside ours) and actuator models (one row per run)."""

from __future__ import annotations

import pandas as pd

from gcpo_cli.compare.gait import LEGS

# Paper, Table "Training time required for executing 10M simulation steps using 12 parallel
# environment runs" (i7-8700K + RTX 2080 Ti), and the behaviour its figure describes.
PAPER_TRAINING_TIME_S = {"RaiSim": 1031.6403, "PyBullet": 2043.9825, "MuJoCo": 1820.8244}
PAPER_BEHAVIOUR = {
    "RaiSim": "sprints forward, gait similar to galloping",
    "PyBullet": "pushes with its hind legs, front legs not used",
    "MuJoCo": "struggles: joint targets not tracked reliably",
}


def duty_factors(result: dict) -> str:
    return " / ".join(f"{result['gait']['legs'][leg]['duty_factor']:.2f}" for leg in LEGS)


def time_basis(result: dict) -> str:
    if result["time_basis"] == "measured":
        return "measured"
    return f"extrapolated from {result['env_steps']:,} steps"


def sims_table(results: list[dict], actuator: str, paper_steps: int) -> pd.DataFrame:
    """Rows: measure; columns: our simulators (with ``actuator``), then the paper's three."""
    runs = [r for r in results if r["actuator"] == actuator]
    ours = {
        f"training time for {paper_steps / 1e6:g} M steps (s)": [
            r["time_paper_steps_s"] for r in runs
        ],
        "training time basis": [time_basis(r) for r in runs],
        "environment steps per second": [r["steps_per_s"] for r in runs],
        "environment steps trained": [r["env_steps"] for r in runs],
        "final average discounted return": [r["final_discounted_return"] for r in runs],
        "mean forward speed of the final policy (m/s)": [
            r["gait"]["mean_forward_speed"] for r in runs
        ],
        f"duty factor {'/'.join(LEGS)}": [duty_factors(r) for r in runs],
        "legs used": [", ".join(r["gait"]["legs_used"]) or "none" for r in runs],
        "falls in the gait test": [r["gait"]["falls"] for r in runs],
        "behaviour": [None] * len(runs),
    }
    frame = pd.DataFrame(ours, index=[f"{r['sim']} ({actuator})" for r in runs]).T
    for name, seconds in PAPER_TRAINING_TIME_S.items():
        paper = dict.fromkeys(ours)
        paper[next(iter(ours))] = seconds
        paper["training time basis"] = "measured (i7-8700K + RTX 2080 Ti)"
        paper["behaviour"] = PAPER_BEHAVIOUR[name]
        frame[f"paper {name}"] = pd.Series(paper)
    return frame.rename_axis("measure").reset_index()


def actuators_table(results: list[dict]) -> pd.DataFrame:
    """One row per simulator x actuator model run."""
    return pd.DataFrame(
        [
            {
                "sim": r["sim"],
                "actuator": r["actuator"],
                "steps_per_s": r["steps_per_s"],
                "time_paper_steps_s": r["time_paper_steps_s"],
                "final_discounted_return": r["final_discounted_return"],
                "mean_forward_speed": r["gait"]["mean_forward_speed"],
                "duty_factor": duty_factors(r),
                "legs_used": ", ".join(r["gait"]["legs_used"]) or "none",
                "falls": r["gait"]["falls"],
            }
            for r in results
        ]
    )
