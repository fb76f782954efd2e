"""Sessions: tests (CI), lint, demo (the pipeline as far as it exists), bench (benchmarks/)."""

from __future__ import annotations

from pathlib import Path

import nox

nox.options.sessions = ["tests"]
nox.options.reuse_existing_virtualenvs = True
PYTHON = "3.11"


@nox.session(python=PYTHON)
def tests(session: nox.Session) -> None:
    """The suite on two pytest-xdist workers: most tests wait on a `gcpo` subprocess's start-up
    and a simulator, so two at a time use a 2-core machine better than one. Whole files go to
    one worker (`--dist loadfile`): some files' tests read what an earlier test of theirs ran."""
    session.install("-e", ".[test]")
    session.run("pytest", "-n", "2", "--dist", "loadfile", *session.posargs)


@nox.session(python=PYTHON)
def lint(session: nox.Session) -> None:
    """ruff, then pyproject.toml's import contracts (layers, no cycles): lint-imports reads the
    package from the working tree, so the package need not be installed here."""
    session.install("ruff", "import-linter")
    session.run("ruff", "check", ".")
    session.run("ruff", "format", "--check", ".")
    session.run("lint-imports", "--no-cache")


@nox.session(python=PYTHON)
def demo(session: nox.Session) -> None:
    """The shipped walking policy evaluated on its own network (pretrained/), then the pipeline,
    shrunk: env layout, a standing rollout, an actuator network, reference generation, a short
    GCPO run (all three phases), its exported policy and its evaluation beside the trot
    controller, the simulator comparison, a paper experiment through `gcpo reproduce --smoke`,
    and figures of them."""
    session.install("-e", ".")
    session.run(  # the shipped walking policy on its network: settled RMS per command, falls
        "gcpo",
        "evaluate",
        "checkpoint=pretrained/gcpo_policy.pt",
        "evaluate.episodes=2",
        "hydra.run.dir=outputs/demo/pretrained",
    )
    session.run("gcpo", "env-info")
    session.run(
        "gcpo",
        "rollout",
        "rollout.duration_s=2.0",
        "rollout.num_envs=4",
        "rollout.integral_gain=1.0",
        "randomization=paper",
        "randomization.noise_scale=0.2",
    )
    session.run("gcpo", "fit-actuator", "debug=smoke", "fit_actuator.name=demo")
    session.run(  # DART data on the network just fitted, as train will use it
        "gcpo",
        "gen-reference",
        "debug=smoke",
        "gen_reference.name=demo",
        "actuator.path=data/actuator/demo.pt",
    )
    session.run(
        "gcpo",
        "train",
        "debug=smoke",
        "algo=gcpo",
        "train.reference=data/reference/demo.parquet",
        "actuator.path=data/actuator/demo.pt",
        "train.export=true",
        "hydra.run.dir=outputs/demo/train",
    )
    session.run(  # every scenario, shrunk, for that policy and the trot controller
        "gcpo",
        "evaluate",
        "debug=smoke",
        "scenario=all",
        "checkpoint=outputs/demo/train",
        "actuator.path=data/actuator/demo.pt",
        "hydra.run.dir=outputs/demo/evaluate",
    )
    session.run(  # PyBullet vs MuJoCo on the ideal PD and the drive model, shrunk
        "gcpo", "compare-sims", "debug=smoke", "hydra.run.dir=outputs/demo/compare_sims"
    )
    session.run(  # one paper experiment end to end, shrunk: its steps, figures and report.md
        "gcpo", "reproduce", "constrained_vs_unconstrained", "--smoke", "--store", "outputs/demo"
    )
    for kind, run in (  # the paper's figure types from the runs above, into outputs/demo/plots
        ("curves", "outputs/demo/train"),
        ("tracking", "outputs/demo/evaluate"),
        ("scatter", "outputs/demo/evaluate"),
        ("sims", "outputs/demo/compare_sims"),
    ):
        session.run("gcpo", "plot", kind, run, "--out", "outputs/demo/plots")


@nox.session(python=PYTHON)
def bench(session: nox.Session) -> None:
    """Each script in benchmarks/ prints one JSON line; BENCHMARKS.md records them (the video
    extra for render_throughput.py, which encodes an MP4 as gcpo render does)."""
    session.install("-e", ".[video]")
    for script in sorted(Path("benchmarks").glob("*.py")):
        session.run("python", str(script), *session.posargs)


@nox.session(python=PYTHON)
def learning(session: nox.Session) -> None:
    """The slow learning benchmark (gcpo, cppo, ppo and rsl_rl's PPO at one budget), not part of
    CI or bench; rsl-rl-lib is its own dependency, installed here only."""
    session.install("-e", ".", "rsl-rl-lib==6.1.0")
    session.run("python", "benchmarks/slow/learning.py", *session.posargs)
