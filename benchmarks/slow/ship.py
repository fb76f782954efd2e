"""Copy the learning benchmark's best GCPO policy and its actuator network into ``pretrained/``.

``pretrained/gcpo_policy.pt`` is the benchmark's chosen GCPO checkpoint (``results.json``'s
``checkpoint``: the kept evaluation its ``select`` picks; ``best.pt`` before the benchmark
chose) reduced to
what evaluation and fine-tuning need (the policy: weights, normaliser, log-std; no optimiser
state), its config's ``actuator.path`` pointing at ``pretrained/anydrive.pt``, the network it
was trained on. Each gets a JSON of provenance: the commands, the commit, the budget and the
evaluation figures, read from the benchmark's own files. Usage:
``python benchmarks/slow/ship.py --bench outputs/bench/learning --net-command "gcpo fit-actuator"``.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pandas as pd
from learning import code_commit  # this script's folder: benchmarks/slow

from gcpo_cli.rl.checkpoint import load_checkpoint, save_checkpoint

NET = "pretrained/anydrive.pt"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--bench", type=Path, required=True, help="the benchmark's --out")
    parser.add_argument("--net", type=Path, required=True, help="the network it trained on")
    parser.add_argument("--net-command", default="gcpo fit-actuator", help="what fitted it")
    parser.add_argument("--net-commit", default=None, help="the commit that fitted it")
    parser.add_argument(
        "--commit", default=None, help="the benchmark's commit, where results.json has none"
    )
    parser.add_argument("--out", type=Path, default=Path("pretrained"))
    args = parser.parse_args()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    results = json.loads((args.bench / "results.json").read_text())
    gcpo = results["results"]["gcpo"]
    if args.net.resolve() != (out / "anydrive.pt").resolve():  # else: shipped already, kept
        sidecar = json.loads(args.net.with_suffix(".json").read_text())
        shutil.copyfile(args.net, out / "anydrive.pt")
        net_info = {
            "file": NET,
            "what": "actuator network (Hwangbo et al. 2019) of the analytic series-elastic drive",
            "command": args.net_command,
            "commit": args.net_commit or code_commit(),
            "seed": sidecar["seed"],
            "validation_rmse_nm": sidecar["rmse_nm"],
            "samples": sidecar["samples"],
        }
        (out / "anydrive.json").write_text(json.dumps(net_info, indent=1) + "\n")

    chosen = Path(gcpo.get("checkpoint", args.bench / "runs/gcpo/checkpoints/best.pt"))
    payload = load_checkpoint(chosen)
    metrics = pd.read_csv(args.bench / "runs" / "gcpo" / "metrics.csv")
    row = metrics[metrics["plan_index"] == payload["info"]["plan_index"] - 1]
    picked = row["eval_rms_forward_max"].iloc[0] if len(row) else float("nan")
    picked_eval = None if pd.isna(picked) else float(picked)  # the chosen step's own, if evaluated
    config = payload["config"]
    config["actuator"]["path"] = NET
    config["train"]["reference"] = "data/reference/walk.parquet (not shipped)"
    state = {"policy": payload["trainer"]["policy"], "counters": payload["trainer"]["counters"]}
    info = {**payload["info"], "shipped_from": str(chosen)}
    save_checkpoint(out / "gcpo_policy.pt", state, payload["arch"], config, info)
    policy_info = {
        "file": "pretrained/gcpo_policy.pt",
        "what": f"the learning benchmark's GCPO {chosen.name}, its pick (scores: selection)",
        "selection": gcpo.get("selection", {}),
        "command": " ".join(
            [
                f"python benchmarks/slow/learning.py --out {args.bench} --net {args.net}",
                f"--algos {','.join(a for a in results['results'] if a != 'trot')}",
                f"--teacher {results.get('teacher', 'trot')}",
                f"--experiment {results.get('experiment', 'walk')}",
                *(
                    [f"--sim {results['sim']}"]
                    if results.get("sim", "pybullet") != "pybullet"
                    else []
                ),
                f"--seed {results['seed']}",
                *(f"--override {o}" for o in results["overrides"]),
                *(f"--reference-override {o}" for o in results.get("reference_overrides", [])),
            ]
        ),
        "commit": results.get("commit") or args.commit or code_commit(),
        "seed": results["seed"],
        "budget": results["budget"],
        "env_steps": gcpo["env_steps"],
        "teacher_steps": gcpo["teacher_steps"],
        "picked_at_env_steps": payload["info"]["env_steps"] + gcpo["teacher_steps"],
        "network": NET,
        "evaluation": {
            "periodic (train.eval) at the pick": {"worst_settled_rms": picked_eval},
            "gcpo evaluate scenario=tracking, 8 episodes": gcpo["tracking"],
            **{
                f"gcpo evaluate scenario={name}": points
                for name, points in gcpo.get("robustness", {}).items()
            },
        },
        "machine": results["machine"],
    }
    (out / "gcpo_policy.json").write_text(json.dumps(policy_info, indent=1) + "\n")
    print(json.dumps({"shipped": [str(p) for p in sorted(out.iterdir())]}))


if __name__ == "__main__":
    main()
