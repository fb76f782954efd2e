"""An experiment's plan: its stages in order, each one's config and content-addressed run directory.

The plan lives in the experiment's own config file (``conf/experiment/<name>.yaml``, key
``reproduce``) so that the settings and the stages that use them are read side by side:

    reproduce:
      about: one line           # what of the paper it reproduces
      minutes: 20               # the time a fresh run takes on the documented machine
      steps:                    # id: [stage, override, ...], run in this order
        actuator: [fit-actuator, fit_actuator.name=auto]
        ppo: [train, experiment=<name>, algo=ppo, "actuator.path={actuator:weights}"]
      plots:                    # [kind, step id or option, ...] -> gcpo plot
        - [curves, ppo, --y, discounted_return]

``{id}`` in an override is that step's run directory, ``{id:key}`` a value of its summary.json.
A step's run directory is ``<store>/<stage>/<digest>``, the digest being that of the config the
stage will run with, so a step whose config (upstream outputs included, through their
content-addressed paths) has been run before is found and reused, by any experiment.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from gcpo_cli.errors import GcpoError
from gcpo_cli.runs import config_digest

STAGES = (
    "env-info",
    "rollout",
    "gen-reference",
    "fit-actuator",
    "train",
    "evaluate",
    "compare-sims",
)
MARKER = ".reproduced.json"  # written into a step's run directory once the stage has succeeded
_REF = re.compile(r"\{([A-Za-z_][\w-]*)(?::([\w.]+))?\}")


@dataclass
class ExperimentStep:
    """One stage run of an experiment plan, as the plan writes it."""

    id: str
    stage: str
    overrides: list[str]  # as written in the plan, references unresolved


@dataclass
class StepRun:
    """A step as the driver ran it (or found it already run), for the report."""

    id: str
    stage: str
    run_dir: Path
    overrides: list[str]  # as run: references resolved
    reused: bool
    wall_s: float


@dataclass
class Plan:
    name: str
    about: str
    minutes: float
    steps: list[ExperimentStep]
    plots: list[list[str]]
    threshold: float | None  # train steps: forward-tracking RMS that counts as "tracking"


def load(name: str, experiment_cfg: DictConfig) -> Plan:
    """The plan of experiment ``name`` from its composed config, checked for what it names."""
    raw = experiment_cfg.get("reproduce")
    if raw is None:
        raise GcpoError(
            f"experiment '{name}' has no 'reproduce' plan (conf/experiment/{name}.yaml)"
        )
    raw = OmegaConf.to_container(raw, resolve=False)
    steps: list[ExperimentStep] = []
    for sid, spec in (raw.get("steps") or {}).items():
        if not isinstance(spec, list) or not spec or spec[0] not in STAGES:
            raise GcpoError(
                f"reproduce.steps.{sid} = {spec!r} in experiment '{name}': expected "
                f"[stage, override, ...] with a stage in {list(STAGES)}"
            )
        for ref in _refs(spec[1:]):
            if ref not in [s.id for s in steps]:
                raise GcpoError(
                    f"reproduce.steps.{sid} refers to '{{{ref}}}': expected an earlier step's id"
                )
        steps.append(ExperimentStep(str(sid), spec[0], [str(o) for o in spec[1:]]))
    if not steps:
        raise GcpoError(f"reproduce.steps of experiment '{name}' is empty: expected a step")
    plots = [[str(x) for x in p] for p in raw.get("plots") or []]
    for p in plots:
        runs = [x for x in p[1:] if x in {s.id for s in steps}]
        if not runs:
            raise GcpoError(f"reproduce.plots entry {p!r}: expected [kind, step id, ...]")
    return Plan(
        name=name,
        about=str(raw.get("about", "")),
        minutes=float(raw.get("minutes", 0)),
        steps=steps,
        plots=plots,
        threshold=raw.get("threshold"),
    )


def _refs(overrides: list[str]) -> list[str]:
    return [m.group(1) for o in overrides for m in _REF.finditer(str(o))]


def substitute(override: str, done: dict[str, Path], dry_run: bool = False) -> str:
    """``{id}`` -> that step's run directory, ``{id:key}`` -> its summary.json value
    (``pending/<id>/<key>`` in a dry run, where the step has not run yet)."""

    def value(m: re.Match) -> str:
        run = done[m.group(1)]
        if m.group(2) is None:
            return str(run)
        if dry_run and not (run / "summary.json").is_file():
            return f"pending/{m.group(1)}/{m.group(2)}"
        summary = json.loads((run / "summary.json").read_text())
        for part in m.group(2).split("."):
            if not isinstance(summary, dict) or part not in summary:
                raise GcpoError(f"{run / 'summary.json'} has no '{m.group(2)}' for {m.group(0)}")
            summary = summary[part]
        return str(summary)

    return _REF.sub(value, override)


def step_digest(cfg: DictConfig) -> str:
    """The content address of a step: its resolved config, less the plan text itself."""
    return config_digest(cfg, exclude=("reproduce",))


def finished(run: Path, digest: str) -> bool:
    """A run directory holds a completed stage of exactly this config."""
    marker = run / MARKER
    if not marker.is_file():
        return False
    try:
        return json.loads(marker.read_text()).get("digest") == digest
    except json.JSONDecodeError:
        return False
