"""Learning benchmark (slow, not CI): gcpo, cppo, ppo and rsl_rl's PPO at one budget.

Every learner gets the same seed, the same environments (``--experiment``, default ``walk_omni``:
forward commands 0-0.8 m/s, sideways and turning ones, changed every 2.5 s; ``walk``: forward only;
the actuator network, the paper's randomisation) and the same
budget of environment steps in all (``--budget``, default 2 M). GCPO's teacher steps count: the
DART reference data (``gcpo gen-reference`` on the same network) is paid out of its budget, so its
Alg. 1 schedule is cut to what is left. Learning is read from the deterministic evaluations in
each run's metrics.csv (``eval_*``, every 10 policy iterations: the nominal robot, no noise, η off,
falls counted), never from training rollouts: steps (and wall-clock minutes, the teacher's data
included) to a settled forward RMS <= 0.15 m/s at every evaluated command with no fall, the
final figures and the wall time. Then each learner's policy
and the trot controller go through ``gcpo evaluate scenario=tracking`` (8 episodes, seed 0). The
policy is chosen among the best ``train.eval.keep`` periodic evaluations' checkpoints
(``experiment=walk``: 4) under another seed (1000 + ``--seed``) by the tracking scenario and the
scenarios of ``--robustness`` (default ``delay`` and ``weak_actuator``, the paper's perturbations
the clones fell under; ``none``: tracking alone): one at issue 18's walking bar in tracking
(no fall, two feet down on >= 99 % of the steps, settled RMS <= 0.10 m/s), then fewest falls in
all of them, then the two-feet bar, then the lowest worst settled forward RMS; without kept
checkpoints, ``best.pt``. The chosen policy goes through the same scenarios at seed 0 for the
report, its falls and forward RMS per grid point into the results.
``--teacher`` names the controller option (``conf/controller``) that records the reference data
and is the baseline (default ``trot_omni_quick``; the shipped policy's full command is in
``pretrained/gcpo_policy.json``: teacher ``trot_force_torque``, its data what
``--reference-override experiment=reference_robust`` composes). ``--sim`` picks
the engine of every stage it runs: the teacher's data, the training and every evaluation
(``--override`` reaches the training runs only; ``--reference-override`` the teacher's
``gen-reference`` only, e.g. its data recorded on randomised robots). Writes
``<out>/learning.png``, ``<out>/results.json`` and ``<out>/results.md``; prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from gcpo_cli.hydra_configs import compose
from gcpo_cli.rl.algorithm import AlgParams, plan

MACHINE = f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}"
THRESHOLD = 0.15
TWO_FEET_PCT = 99.0  # issue 18: at least two feet down on this share of the tracking steps
WALK_RMS = 0.10  # issue 18: the shipped policy's settled forward RMS at every forward command
EVAL_COMMANDS = ("0.25_0_0", "0.5_0_0", "0.8_0_0")


def code_commit() -> str:
    """The commit of the code that runs the benchmark (its provenance; ship.py reads it)."""
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=root)
    return out.stdout.strip() or "unknown"


def gcpo(cwd: Path, *args: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "gcpo_cli", *args], cwd=cwd, check=True)
    return time.perf_counter() - start


def plan_steps(schedule: dict, algo: str, batch: int) -> int:
    """Environment steps of Alg. 1's plan: one batch per policy iteration."""
    steps = plan(AlgParams(name=algo, **schedule), batch)
    return batch * sum(s.kind != "guided" for s in steps)


def schedules(budget: int, teacher: int, seed: int, experiment: str) -> tuple[dict[str, dict], int]:
    """Alg. 1's schedule per learner, sized to ``budget`` steps in all: gcpo keeps the
    experiment's aCPPO phase and gets as many hCPPO iterations as the rest allows; cppo and ppo
    run the same number of hCPPO iterations and a longer aCPPO phase (c_max scaled up)."""
    cfg = compose("train", [f"experiment={experiment}", f"seed={seed}"])
    base = {k: cfg.algo.schedule[k] for k in cfg.algo.schedule}
    batch = int(cfg.train.num_envs) * int(cfg.train.n_steps)
    hard = math.ceil(base["c_max_hard"] / batch) * batch
    soft_gcpo = plan_steps({**base, "hard_iterations": 0}, "gcpo", batch)
    h = (budget - teacher - soft_gcpo) // hard
    if h < 0:
        raise SystemExit(f"budget {budget} is below the teacher's {teacher} + aCPPO {soft_gcpo}")
    out = {"gcpo": {**base, "hard_iterations": int(h)}}
    per_outer = (budget - h * hard) // base["outer_iterations"] // batch * batch
    for algo in ("cppo", "ppo"):
        out[algo] = {**base, "hard_iterations": int(h), "c_max": int(per_outer)}
    return out, batch


def first_walking(m: pd.DataFrame) -> pd.Series | None:
    """The first periodic evaluation at the bar: worst settled forward RMS <= 0.15, no fall."""
    rows = m[m["eval_rms_forward_max"].notna()]
    ok = rows[(rows["eval_rms_forward_max"] <= THRESHOLD) & (rows["eval_falls"] == 0)]
    return ok.iloc[0] if len(ok) else None


def steps_to_threshold(m: pd.DataFrame, offset: int) -> int | None:
    row = first_walking(m)
    return None if row is None else int(row["env_steps"]) + offset


def minutes_to_threshold(m: pd.DataFrame, teacher_wall: float | None) -> float | None:
    """Wall-clock minutes to the first evaluation at the bar: the training's own clock at that
    row (metrics.csv ``wall_s``, the stage's start-up left out) plus, for GCPO, the time its
    reference data took to record (None when that data was made by an earlier invocation
    that did not time it)."""
    row = first_walking(m)
    if row is None or teacher_wall is None:
        return None
    return round((float(row["wall_s"]) + teacher_wall) / 60.0, 1)


def summary(m: pd.DataFrame, offset: int, wall: float, teacher_wall: float | None) -> dict:
    rows = m[m["eval_rms_forward_max"].notna()]
    last = rows.iloc[-1]
    best = rows.loc[(rows["eval_rms_forward_max"] + 1e3 * rows["eval_falls"]).idxmin()]
    return {
        "env_steps": int(m["env_steps"].iloc[-1]) + offset,
        "wall_s": round(wall, 1),
        "steps_to_rms_0.15_no_fall": steps_to_threshold(m, offset),
        "minutes_to_rms_0.15_no_fall": minutes_to_threshold(m, teacher_wall),
        "final_eval": {c: round(float(last[f"eval_rms_forward_{c}"]), 4) for c in EVAL_COMMANDS},
        "final_eval_falls": int(last["eval_falls"]),
        "best_eval_rms_max": round(float(best["eval_rms_forward_max"]), 4),
        "best_eval_at_steps": int(best["env_steps"]) + offset,
        "final_eval_kappa_joint_acceleration_pct": round(
            float(last["eval_kappa_joint_acceleration_pct"]), 3
        ),
        "final_eval_kappa_joint_speed_pct": round(float(last["eval_kappa_joint_speed_pct"]), 4),
    }


def tracking(cwd: Path, where: Path, net: Path, agent: list[str], reuse: bool, sim: str) -> dict:
    """The tracking scenario of ``agent``: ``[checkpoint=...]``, or the teacher's controller
    overrides (:func:`teacher_overrides`)."""
    name = "policy" if agent[0].startswith("checkpoint=") else "trot"
    summary = where / name / "tracking" / "summary.csv"
    if not (reuse and summary.is_file()):
        _evaluate(cwd, where, net, [*agent, f"sim={sim}"])
    frame = pd.read_csv(summary)
    keep = [
        "command_forward",
        "command_lateral",
        "command_yaw_rate",
        "falls",
        "rms_forward_settled",
        "rms_lateral",
        "rms_yaw_rate",
        "two_feet_pct",
        "violation_pct_joint_speed",
        "violation_pct_joint_acceleration",
    ]
    return {"segments": frame[keep].round(4).to_dict("records")}


def select(
    cwd: Path, run: Path, net: Path, reuse: bool, seed: int, sim: str, scenarios: list[str]
) -> tuple[Path, dict]:
    """The kept checkpoint (``eval_*.pt``) that does best under ``seed`` (the report's is 0, so
    the choice is not fitted to the figures reported) and each candidate's score; ``best.pt`` if
    none was kept. Best: one that meets issue 18's walking bar in the tracking scenario (no fall,
    two feet down on ``TWO_FEET_PCT`` of the steps, settled forward RMS <= ``WALK_RMS`` at every
    forward command), then fewest falls in the tracking scenario and the robustness
    ``scenarios`` together, then the two-feet bar alone, then the lowest worst settled forward
    RMS. The bar comes first because it is the specification: ranked by falls first, a run whose
    only candidate at the bar fell under the delays picked one at 0.134 m/s RMS at 0.8 m/s
    (BENCHMARKS.md "Learning", 2026-12-24, half the environments weak)."""
    candidates = sorted(run.glob("checkpoints/eval_*.pt"))
    if not candidates:
        return run / "checkpoints" / "best.pt", {}
    scores = {}
    for checkpoint in candidates:
        where = run.parent.parent / "select" / run.name / checkpoint.stem
        summary = where / "policy" / "tracking" / "summary.csv"
        if not (reuse and summary.is_file()):
            _evaluate(cwd, where, net, [f"checkpoint={checkpoint}", f"seed={seed}", f"sim={sim}"])
        f = pd.read_csv(summary)
        forward = f[(f["command_forward"] > 0) & (f["command_lateral"] == 0)]
        forward = forward[forward["command_yaw_rate"] == 0]
        feet = float(pd.read_csv(summary.with_name("variants.csv"))["two_feet_pct"].iloc[0])
        score = {"tracking_falls": int(f["falls"].sum())}
        for name in scenarios:
            points = robustness(cwd, where / name, net, checkpoint, name, reuse, sim, seed)
            score[f"{name}_falls"] = sum(v["falls"] for v in points.values())
        score["falls"] = sum(score.values())
        score["two_feet_pct"] = feet
        score["worst_settled_rms"] = float(forward["rms_forward_settled"].max())
        scores[checkpoint.name] = score
    best = min(scores, key=lambda name: rank(scores[name]))  # on the unrounded figures
    for s in scores.values():  # rounded for the report
        s["two_feet_pct"] = round(s["two_feet_pct"], 2)
        s["worst_settled_rms"] = round(s["worst_settled_rms"], 4)
    return run / "checkpoints" / best, scores


def rank(score: dict) -> tuple:
    """``select``'s order of a candidate's score (smaller is better): at the walking bar, falls,
    at the two-feet bar, worst settled forward RMS."""
    feet = score["two_feet_pct"] >= TWO_FEET_PCT
    walks = score["tracking_falls"] == 0 and feet and score["worst_settled_rms"] <= WALK_RMS
    return not walks, score["falls"], not feet, score["worst_settled_rms"]


def _evaluate(cwd: Path, where: Path, net: Path, agent: list[str]) -> None:
    gcpo(
        cwd,
        "evaluate",
        *agent,
        "scenario=tracking",
        f"actuator.path={net}",
        "evaluate.episodes=8",
        f"hydra.run.dir={where}",
    )


def teacher_overrides(teacher: str, reference_overrides: list[str]) -> list[str]:
    """The controller that recorded the data, for its own evaluation: the option and any
    ``controller.*`` key the reference overrides set (``controller.duty=0.535`` changed the
    teacher, so its baseline must have it too)."""
    keys = [o for o in reference_overrides if o.lstrip("+~").startswith("controller.")]
    return [f"controller={teacher}", *keys]


def robustness(
    cwd: Path,
    where: Path,
    net: Path,
    checkpoint: Path,
    scenario: str,
    reuse: bool,
    sim: str,
    seed: int = 0,
) -> dict:
    """Falls and forward RMS of ``checkpoint`` at every grid point of ``scenario`` (its own
    episodes; seed 0 as ``gcpo evaluate scenario=<name>`` runs it by hand)."""
    variants = where / "policy" / scenario / "variants.csv"
    if not (reuse and variants.is_file()):
        gcpo(
            cwd,
            "evaluate",
            f"checkpoint={checkpoint}",
            f"scenario={scenario}",
            "evaluate.compare_trot=false",
            f"actuator.path={net}",
            f"sim={sim}",
            f"seed={seed}",
            f"hydra.run.dir={where}",
        )
    frame = pd.read_csv(variants)
    return {
        str(row["label"]): {"falls": int(row["falls"]), "rms_forward": round(row["rms_forward"], 4)}
        for _, row in frame.iterrows()
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("outputs/bench/learning"))
    parser.add_argument("--net", type=Path, default=None, help="fitted actuator network (.pt)")
    parser.add_argument("--algos", default="gcpo,cppo,ppo,rsl_rl")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--budget", type=int, default=2_000_000)
    parser.add_argument(
        "--robustness",
        default="delay,weak_actuator",
        help="evaluate scenarios the chosen policy goes through (none: skip)",
    )
    parser.add_argument(
        "--override", action="append", default=[], help="a Hydra override for every train run"
    )
    parser.add_argument(
        "--reference-override",
        action="append",
        default=[],
        help="a Hydra override for the teacher's gen-reference run",
    )
    parser.add_argument(
        "--reuse", action="store_true", help="keep runs and evaluations already in --out"
    )
    parser.add_argument(
        "--teacher",
        default="trot_omni_quick",
        help="the controller option of the reference data and baseline",
    )
    parser.add_argument(
        "--experiment",
        default="walk_omni",
        help="the train experiment (walk_omni, or walk: forward commands only)",
    )
    parser.add_argument(
        "--sim",
        choices=("pybullet", "mujoco"),
        default="pybullet",
        help="the engine of every stage",
    )
    args = parser.parse_args()
    commit = code_commit()  # before the runs: the tree they ran on
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    net = args.net.resolve() if args.net else out / "data" / "actuator" / "anydrive.pt"
    if not net.exists():
        gcpo(out, "fit-actuator")
    reference = out / "data" / "reference" / "walk.parquet"
    timing = reference.with_name("walk.wall_s.json")  # how long the teacher's data took
    if not reference.exists():
        teacher_wall = gcpo(
            out,
            "gen-reference",
            "gen_reference.name=walk",
            f"actuator.path={net}",
            f"seed={args.seed}",
            f"controller={args.teacher}",
            f"sim={args.sim}",
            *args.reference_override,
        )
        timing.write_text(json.dumps({"wall_s": teacher_wall}))
    recorded = json.loads(timing.read_text())["wall_s"] if timing.is_file() else None
    meta = json.loads(reference.with_suffix(".json").read_text())
    recorded_on = meta["config"]["sim"]["backend"]
    if recorded_on != args.sim:  # data kept in --out from a run on the other engine
        raise SystemExit(
            f"{reference}: the teacher's data was recorded on {recorded_on}, not on --sim "
            f"{args.sim}; use another --out, or remove it to record it again"
        )
    n_envs = meta["config"]["gen_reference"]["num_envs"]
    teacher = int(round(sum(s["duration_s"] for s in meta["schedule"]) / meta["control_dt"]))
    teacher *= n_envs  # every step the teacher took, kept in the dataset or cut with a fall
    plans, _ = schedules(args.budget, teacher, args.seed, args.experiment)
    scenarios = [] if args.robustness == "none" else args.robustness.split(",")
    results: dict[str, dict] = {}
    curves: dict[str, pd.DataFrame] = {}
    for algo in args.algos.split(","):
        run = out / "runs" / algo
        offset = teacher if algo == "gcpo" else 0
        if args.reuse and (run / "checkpoints" / "best.pt").is_file():
            wall = float(pd.read_csv(run / "metrics.csv")["wall_s"].iloc[-1])
        elif algo == "rsl_rl":
            start = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    str(Path(__file__).with_name("rsl_rl_ppo.py")),
                    "--out",
                    str(run),
                    "--net",
                    str(net),
                    "--seed",
                    str(args.seed),
                    "--budget",
                    str(args.budget),
                    "--experiment",
                    args.experiment,
                    "--sim",
                    args.sim,
                ],
                cwd=out,
                check=True,
            )
            wall = time.perf_counter() - start
        else:
            s = plans[algo]
            wall = gcpo(
                out,
                "train",
                f"experiment={args.experiment}",
                f"algo={algo}",
                f"seed={args.seed}",
                f"actuator.path={net}",
                f"train.reference={reference}",
                f"sim={args.sim}",
                *(f"algo.schedule.{k}={v}" for k, v in s.items()),
                *args.override,
                f"hydra.run.dir={run}",
            )
        m = pd.read_csv(run / "metrics.csv")
        curves[algo] = m.assign(total_steps=m["env_steps"] + offset)
        results[algo] = summary(m, offset, wall, recorded if algo == "gcpo" else 0.0)
        if algo == "gcpo":
            results[algo]["teacher_steps"] = teacher
        select_seed = 1000 + args.seed  # not the report's 0
        chosen, candidates = select(out, run, net, args.reuse, select_seed, args.sim, scenarios)
        results[algo]["checkpoint"] = str(chosen)
        results[algo]["selection"] = candidates
        report = out / "evaluate" / algo / chosen.stem  # --reuse: never another pick's figures
        results[algo]["tracking"] = tracking(
            out, report, net, [f"checkpoint={chosen}"], args.reuse, args.sim
        )
        results[algo]["robustness"] = {
            name: robustness(out, report / name, net, chosen, name, args.reuse, args.sim)
            for name in scenarios
        }
    teacher_agent = teacher_overrides(args.teacher, args.reference_override)
    trot = tracking(out, out / "evaluate" / "trot", net, teacher_agent, args.reuse, args.sim)
    results["trot"] = {"tracking": trot}
    _plot(curves, teacher, out / "learning.png")
    line = {
        "benchmark": "learning",
        "budget": args.budget,
        "overrides": args.override,
        "reference_overrides": args.reference_override,
        "robustness": scenarios,
        "teacher": args.teacher,
        "experiment": args.experiment,
        "sim": args.sim,
        "results": results,
        "seed": args.seed,
        "commit": commit,
        "machine": MACHINE,
        "figure": str(out / "learning.png"),
    }
    (out / "results.json").write_text(json.dumps(line, indent=1))
    (out / "results.md").write_text(_markdown(results))
    print(json.dumps(line))


def _markdown(results: dict) -> str:
    learners = [a for a in results if a != "trot"]
    rows = ["| | " + " | ".join(learners) + " |", "|---|" + "---|" * len(learners)]
    for key in (
        "env_steps",
        "wall_s",
        "steps_to_rms_0.15_no_fall",
        "minutes_to_rms_0.15_no_fall",
        "final_eval",
        "final_eval_falls",
        "best_eval_rms_max",
        "final_eval_kappa_joint_acceleration_pct",
        "final_eval_kappa_joint_speed_pct",
    ):
        rows.append(f"| {key} | " + " | ".join(str(results[a].get(key)) for a in learners) + " |")
    scenarios = dict.fromkeys(k for a in learners for k in results[a].get("robustness", {}))
    for name in scenarios:  # the chosen policy's falls per grid point
        cells = [
            ", ".join(
                f"{label or 'nominal'}: {v['falls']}"
                for label, v in results[a].get("robustness", {}).get(name, {}).items()
            )
            for a in learners
        ]
        rows.append(f"| {name} falls | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def _plot(curves: dict[str, pd.DataFrame], teacher: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("eval_rms_forward_max", "worst settled forward RMS (m/s)"),
        ("eval_falls", "falls in the evaluation"),
        ("eval_kappa_joint_acceleration_pct", "κ |q̈| > 300 rad/s² (% steps)"),
        ("reward_mean", "training reward / step"),
    ]
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.6))
    for ax, (col, label) in zip(axes, panels, strict=True):
        for algo, m in curves.items():
            if col in m:  # rsl_rl's metrics hold the evaluations, not our training figures
                rows = m[m[col].notna()]
                ax.plot(rows["total_steps"] / 1e6, rows[col], label=algo, marker=".")
        ax.set(xlabel="environment steps in all (M)", ylabel=label)
    axes[0].axhline(THRESHOLD, color="k", lw=0.5, ls="--")
    axes[0].set_ylim(0, 1.0)
    for ax in axes:
        ax.axvline(teacher / 1e6, color="grey", lw=0.5, ls=":")
    axes[0].legend()
    fig.suptitle("deterministic evaluations during training (dotted: gcpo's teacher steps)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
