"""``gcpo reproduce``: plans checked on load, content addresses shared across experiments, and a
real (smoke) run that is found again instead of rerun."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from omegaconf import OmegaConf
from test_cli import gcpo

from gcpo_cli.errors import GcpoError
from gcpo_cli.hydra_configs import config_dir
from gcpo_cli.reproduce.driver import plan_of, reproduce
from gcpo_cli.reproduce.plan import load, substitute

EXPERIMENTS = sorted(
    p.stem for p in (config_dir() / "experiment").glob("*.yaml") if "reproduce" in OmegaConf.load(p)
)


@pytest.mark.parametrize(
    ("plan", "message"),
    [
        ({"steps": {"a": ["nostage"]}}, "expected [stage, override, ...]"),
        ({"steps": {"a": ["train", "x={b}"], "b": ["train"]}}, "refers to '{b}'"),
        ({"steps": {}}, "is empty"),
        ({"steps": {"a": ["train"]}, "plots": [["curves", "--y", "x"]]}, "[kind, step id, ...]"),
    ],
)
def test_bad_plans_are_refused_with_the_key(plan, message):
    with pytest.raises(GcpoError, match=re.escape(message)):
        load("x", OmegaConf.create({"reproduce": plan}))


def test_references_resolve_to_run_directories_and_summary_values(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"weights": "w.pt", "a": {"b": 3}}))
    done = {"net": tmp_path}
    assert substitute("actuator.path={net:weights}", done) == "actuator.path=w.pt"
    assert substitute("x={net:a.b} y={net}", done) == f"x=3 y={tmp_path}"
    with pytest.raises(GcpoError, match="has no 'nope'"):
        substitute("{net:nope}", done)


def test_every_experiment_plans_and_shares_its_training_runs(tmp_path):
    assert set(EXPERIMENTS) == {
        "constrained_vs_unconstrained",
        "constraint_following",
        "guidance_ablation",
        "robustness",
        "sim_compare",
    }
    runs = {name: reproduce(name, tmp_path / "store", dry_run=True) for name in EXPERIMENTS}
    assert all(plan_of(name).minutes > 0 for name in EXPERIMENTS)
    gcpo_runs = {
        r.run_dir for steps in runs.values() for r in steps if r.id == "gcpo" and r.stage == "train"
    }
    assert len(gcpo_runs) == 1  # the same config in three experiments: one run directory
    nets = {r.run_dir for steps in runs.values() for r in steps if r.stage == "fit-actuator"}
    assert len(nets) == 1  # every experiment fits the same network
    # and records the same teacher's data: gcpo's digest sees only a pending path to it here
    data = {r.run_dir for steps in runs.values() for r in steps if r.stage == "gen-reference"}
    assert len(data) == 1
    assert not (tmp_path / "store").exists()  # a dry run runs nothing


PLAN = """
reproduce:
  about: a reference dataset, then a stage that reads a value of its summary
  minutes: 1
  steps:
    reference: [gen-reference, debug=smoke, actuator=sea, gen_reference.name=auto]
    layout: [env-info, "seed={reference:rows}"]
"""


def test_a_reproduction_runs_then_is_found_again_until_an_output_is_gone(tmp_path):
    """A small plan of one's own (a path instead of a name) through the driver three times
    (the committed plans are composed step by step above; `nox -s demo` runs one as a smoke)."""
    (tmp_path / "mine.yaml").write_text(PLAN)
    store = tmp_path / "store"

    def run() -> list[dict]:
        res = gcpo("reproduce", "mine.yaml", "--store", str(store), cwd=tmp_path)
        assert res.returncode == 0, res.stderr[-3000:]
        return json.loads((store / "mine" / "steps.json").read_text())["steps"]

    steps = run()
    assert [s["reused"] for s in steps] == [False, False]
    reference = Path(steps[0]["run_dir"])
    # the dataset is named by the digest of its config, the same digest as its run directory
    dataset = tmp_path / "data" / "reference" / f"trot-{reference.name}.parquet"
    rows = json.loads((reference / "summary.json").read_text())["rows"]
    assert dataset.is_file() and f"seed={rows}" in steps[1]["overrides"]
    assert "| reference | gen-reference |" in (store / "mine" / "report.md").read_text()
    assert [s["reused"] for s in run()] == [True, True]
    dataset.unlink()  # an output a later step reads is gone: only the step that made it reruns
    assert [s["reused"] for s in run()] == [False, True]
    assert dataset.is_file()
