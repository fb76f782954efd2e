"""``gcpo reproduce <experiment>``: run an experiment's stages in order, reusing finished ones.

Each step runs as its own ``gcpo <stage>`` process (the same command a user would type, with
its Hydra run directory set to the step's content address), so a step fails, resumes and is
reused exactly as that stage does on its own. Train steps get ``resume=own``: a driver that is
killed and rerun continues a half-finished training from its last checkpoint.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from omegaconf import OmegaConf
from rich.console import Console

from gcpo_cli.errors import GcpoError
from gcpo_cli.hydra_app import compose_checked
from gcpo_cli.hydra_configs import config_dir
from gcpo_cli.reproduce.experiment_report import write_report
from gcpo_cli.reproduce.plan import (
    MARKER,
    Plan,
    StepRun,
    finished,
    load,
    step_digest,
    substitute,
)
from gcpo_cli.runs import write_json

# summary.json keys that name a file a later step reads (reuse needs them still on disk)
_OUTPUT_KEYS = ("weights", "torchscript", "dataset")


def plan_of(name: str) -> Plan:
    """An experiment of ``conf/experiment/`` by name, or a plan file of one's own by path.
    Read from the file itself: an experiment may override groups only some stages have."""
    own = Path(name)
    if own.suffix == ".yaml" and own.is_file():
        return load(own.stem, OmegaConf.load(own))
    folder = config_dir() / "experiment"
    path = folder / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.yaml"))
        raise GcpoError(
            f"unknown experiment '{name}': expected one of {known} (conf/experiment/) "
            "or the path of a .yaml plan"
        )
    return load(name, OmegaConf.load(path))


def reproduce(
    name: str, store: Path, smoke: bool = False, extra: tuple[str, ...] = (), dry_run: bool = False
) -> list[StepRun]:
    """Run (or find) every step of the plan, then its plots and report (into ``<store>/<name>``,
    ``<store>/<name>-smoke`` with ``smoke``); returns the steps as run or found."""
    console = Console(stderr=True)
    plan = plan_of(name)
    out = store / (f"{plan.name}-smoke" if smoke else plan.name)
    console.print(f"[bold]{name}[/]: {plan.about} (about {plan.minutes:g} min from scratch)")
    start = time.perf_counter()
    done: dict[str, Path] = {}
    runs: list[StepRun] = []
    for k, step in enumerate(plan.steps, 1):
        overrides = [substitute(o, done, dry_run) for o in step.overrides]
        if step.stage == "train":
            overrides.append("resume=own")
        overrides += [*(["debug=smoke"] if smoke else []), *extra]
        [cfg] = compose_checked(step.stage.replace("-", "_"), overrides)
        digest = step_digest(cfg)
        run = store / step.stage / digest
        done[step.id] = run
        label = f"[{k}/{len(plan.steps)}] {step.id} ({step.stage})"
        if finished(run, digest) and _outputs_exist(run):
            console.print(f"{label}: reused {run}")
            runs.append(StepRun(step.id, step.stage, run, overrides, True, 0.0))
            continue
        console.print(f"{label}: gcpo {step.stage} {' '.join(overrides)} -> {run}")
        if dry_run:
            runs.append(StepRun(step.id, step.stage, run, overrides, False, 0.0))
            continue
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "gcpo_cli", step.stage, *overrides, f"hydra.run.dir={run}"]
        code = subprocess.run(cmd).returncode
        if code != 0:
            console.print(f"[red]{label} failed (exit code {code}); rerun to continue from {run}")
            raise SystemExit(code)
        wall = time.perf_counter() - t0
        write_json(
            run / MARKER,
            {
                "digest": digest,
                "stage": step.stage,
                "overrides": overrides,
                "wall_s": wall,
                "outputs": _outputs(run),
            },
        )
        runs.append(StepRun(step.id, step.stage, run, overrides, False, wall))
    if dry_run:
        return runs
    figures = [_plot(entry, done, out / "plots") for entry in plan.plots]
    wall = time.perf_counter() - start
    write_json(
        out / "steps.json",
        {
            "experiment": name,
            "smoke": smoke,
            "extra_overrides": list(extra),
            "wall_s": wall,
            "stated_minutes": plan.minutes,
            "steps": [{**r.__dict__, "run_dir": str(r.run_dir)} for r in runs],
            "figures": [str(f) for fs in figures for f in fs],
        },
    )
    report = write_report(plan, runs, figures, out, wall)
    console.print(f"wrote {report} ({wall / 60:.1f} min; stated {plan.minutes:g} min from scratch)")
    return runs


def _outputs(run: Path) -> list[str]:
    summary = json.loads((run / "summary.json").read_text())
    return [str(summary[k]) for k in _OUTPUT_KEYS if k in summary]


def _outputs_exist(run: Path) -> bool:
    marker = json.loads((run / MARKER).read_text())
    return all(Path(p).exists() for p in marker.get("outputs", []))


def _plot(entry: list[str], done: dict[str, Path], out: Path) -> list[Path]:
    kind, *rest = entry
    args = [str(done[x]) if x in done else x for x in rest]
    cmd = [sys.executable, "-m", "gcpo_cli", "plot", kind, *args, "--out", str(out)]
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stderr)
        raise SystemExit(result.returncode)
    return [
        Path(line.removeprefix("wrote "))
        for line in result.stdout.splitlines()
        if line.startswith("wrote ")
    ]
