"""Sessions: tests (CI), lint, demo (the pipeline as far as it exists), bench (benchmarks/)."""

from __future__ import annotations

from pathlib import Path

import nox

nox.options.sessions = ["tests"]
nox.options.reuse_existing_virtualenvs = True
PYTHON = "3.11"


@nox.session(python=PYTHON)
def tests(session: nox.Session) -> None:
    session.install("-e", ".[test]")
    session.run("pytest", *session.posargs)


@nox.session(python=PYTHON)
def lint(session: nox.Session) -> None:
    session.install("ruff")
    session.run("ruff", "check", ".")
    session.run("ruff", "format", "--check", ".")


@nox.session(python=PYTHON)
def demo(session: nox.Session) -> None:
    """The pipeline so far: env layout, a standing rollout, a short reference generation."""
    session.install("-e", ".")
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
    session.run("gcpo", "gen-reference", "debug=smoke", "gen_reference.name=demo")


@nox.session(python=PYTHON)
def bench(session: nox.Session) -> None:
    """Each script in benchmarks/ prints one JSON line; BENCHMARKS.md records them."""
    session.install("-e", ".")
    for script in sorted(Path("benchmarks").glob("*.py")):
        session.run("python", str(script), *session.posargs)
