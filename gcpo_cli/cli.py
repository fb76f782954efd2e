"""The ``gcpo`` command line: one subcommand per pipeline stage, each a Hydra app.

Everything after the subcommand goes to Hydra unchanged: overrides (``sim=pybullet``,
``rollout.num_envs=8``), ``-m`` sweeps, ``--cfg job``, ``--help`` for the config groups.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from gcpo_cli.hydra_app import run_stage

app = typer.Typer(
    help="Guided Constrained Policy Optimization for a simulated ANYmal (Gangapurwala et al. 2020)."
    " Each command is a Hydra app: pass overrides such as `sim=pybullet seed=3`, `-m` for sweeps,"
    " `--cfg job` to print the config, `--help` after a command for its config groups.",
    no_args_is_help=True,
    add_completion=False,
)
_HYDRA_ARGS = {"allow_extra_args": True, "ignore_unknown_options": True, "help_option_names": []}


@app.command("env-info", context_settings=_HYDRA_ARGS)
def env_info(ctx: typer.Context) -> None:
    """Print the robot, the observation/action layout and the resolved config."""
    from gcpo_cli.stages import env_info as stage

    run_stage("env_info", "gcpo env-info", stage.run, stage.validate, list(ctx.args))


@app.command("rollout", context_settings=_HYDRA_ARGS)
def rollout(ctx: typer.Context) -> None:
    """Run a fixed controller (stand, replay) in the environment and report what it measured."""
    from gcpo_cli.stages import rollout as stage

    run_stage("rollout", "gcpo rollout", stage.run, stage.validate, list(ctx.args))


@app.command("gen-reference", context_settings=_HYDRA_ARGS)
def gen_reference(ctx: typer.Context) -> None:
    """Run the trot controller over a command schedule; write reference state-action pairs."""
    from gcpo_cli.stages import gen_reference as stage

    run_stage("gen_reference", "gcpo gen-reference", stage.run, stage.validate, list(ctx.args))


@app.command("fit-actuator", context_settings=_HYDRA_ARGS)
def fit_actuator(ctx: typer.Context) -> None:
    """Collect drive data (or read a real log) and fit the actuator network to it."""
    from gcpo_cli.stages import fit_actuator as stage

    run_stage("fit_actuator", "gcpo fit-actuator", stage.run, stage.validate, list(ctx.args))


@app.command("train", context_settings=_HYDRA_ARGS)
def train(ctx: typer.Context) -> None:
    """Train a policy: PPO, CPPO (aCPPO + hCPPO) or GCPO (Alg. 1), on the actuator network."""
    from gcpo_cli.stages import train as stage

    run_stage("train", "gcpo train", stage.run, stage.validate, list(ctx.args))


@app.command("evaluate", context_settings=_HYDRA_ARGS)
def evaluate(
    ctx: typer.Context,
    delay_ms: Annotated[
        float | None, typer.Option(help="control delay drawn from U[0, d] ms each step")
    ] = None,
    gravity: Annotated[float | None, typer.Option(help="gravity, m/s^2")] = None,
    push_n: Annotated[float | None, typer.Option(help="horizontal push on the base, N")] = None,
    push_s: Annotated[float | None, typer.Option(help="push duration, s")] = None,
    weak_joint: Annotated[
        str | None, typer.Option(help="joint whose drive gain drops to 24, e.g. LF_KFE")
    ] = None,
    payload: Annotated[
        float | None, typer.Option(help="base mass added, as a fraction (0.1 = +10 %)")
    ] = None,
    control_hz: Annotated[
        float | None, typer.Option(help="controller rate, 400/k Hz (drives stay at 400 Hz)")
    ] = None,
) -> None:
    """Run the paper's robustness scenarios for checkpoint=<run dir> or controller=trot.

    Each option sets the matching perturb.* key (also a Hydra override) in every scenario run.
    """
    from gcpo_cli.stages import evaluate as stage

    knobs = {
        "delay_ms": delay_ms,
        "gravity": gravity,
        "push_n": push_n,
        "push_s": push_s,
        "weak_joint": weak_joint,
        "payload": payload,
        "control_hz": control_hz,
    }
    overrides = [f"perturb.{k}={v}" for k, v in knobs.items() if v is not None]
    run_stage("evaluate", "gcpo evaluate", stage.run, stage.validate, [*ctx.args, *overrides])


@app.command("render", context_settings=_HYDRA_ARGS)
def render(ctx: typer.Context) -> None:
    """Video (MP4 + GIF) of checkpoint=<run dir>'s policy and/or controllers, side by side."""
    from gcpo_cli.stages import render as stage

    run_stage("render", "gcpo render", stage.run, stage.validate, list(ctx.args))


@app.command("compare-sims", context_settings=_HYDRA_ARGS)
def compare_sims(ctx: typer.Context) -> None:
    """Train PPO on the forward-sprint task per simulator x actuator model; time and gait tables."""
    from gcpo_cli.stages import compare_sims as stage

    run_stage("compare_sims", "gcpo compare-sims", stage.run, stage.validate, list(ctx.args))


@app.command("reproduce", context_settings=_HYDRA_ARGS)
def reproduce(
    ctx: typer.Context,
    name: Annotated[
        str, typer.Argument(help="an experiment of conf/experiment/, or a .yaml plan's path")
    ],
    smoke: Annotated[
        bool, typer.Option(help="add debug=smoke to every step: the whole plan in minutes")
    ] = False,
    store: Annotated[
        Path, typer.Option(help="where steps run, one directory per config digest")
    ] = Path("outputs/reproduce"),
    dry_run: Annotated[bool, typer.Option(help="print each step's command; run nothing")] = False,
) -> None:
    """Run a paper experiment's stages in order (reusing any already run with the same config),
    then its plots and report.md. Extra overrides (seed=1) go to every step."""
    from gcpo_cli.errors import GcpoError
    from gcpo_cli.hydra_app import fail
    from gcpo_cli.reproduce.driver import reproduce as run_plan

    try:
        run_plan(name, store, smoke, tuple(ctx.args), dry_run)
    except GcpoError as exc:
        fail(str(exc), exc.exit_code)


@app.command("plot")
def plot(
    kind: Annotated[
        str, typer.Argument(help="kde, scatter, curves, tracking, torque, sims, actuator")
    ],
    run_dirs: Annotated[list[Path], typer.Argument(help="run directories of the stage it reads")],
    out: Annotated[Path | None, typer.Option(help="directory (default: <first run>/plots)")] = None,
    format: Annotated[str, typer.Option("--format", help="png, pdf or both")] = "png",
    y: Annotated[str, typer.Option(help="curves: the metrics.csv column")] = "discounted_return",
    scenario: Annotated[
        str | None, typer.Option(help="evaluate scenario to read (default per kind)")
    ] = None,
) -> None:
    """Draw one of the paper's figures from run directories (PNG/PDF + a JSON of the numbers)."""
    from gcpo_cli.errors import GcpoError
    from gcpo_cli.hydra_app import fail
    from gcpo_cli.plot.kinds import render

    target = out if out is not None else run_dirs[0] / "plots"
    try:
        paths = render(kind, run_dirs, target, format, y, scenario)
    except GcpoError as exc:
        fail(str(exc), exc.exit_code)
    for path in paths:
        typer.echo(f"wrote {path}")


@app.command("export")
def export(
    checkpoint: Annotated[
        Path, typer.Argument(help="a checkpoint, e.g. <run>/checkpoints/last.pt")
    ],
    out: Annotated[
        Path | None, typer.Option(help="directory (default: the checkpoint's run)")
    ] = None,
) -> None:
    """Write the policy (normaliser included) as TorchScript and ONNX for deployment."""
    from gcpo_cli.errors import GcpoError
    from gcpo_cli.hydra_app import fail
    from gcpo_cli.rl.checkpoint import export as export_policy

    target = out if out is not None else checkpoint.resolve().parent.parent
    try:
        paths = export_policy(checkpoint, target)
    except GcpoError as exc:
        fail(str(exc), exc.exit_code)
    for path in paths:
        typer.echo(f"wrote {path}")


def main() -> None:
    app()
