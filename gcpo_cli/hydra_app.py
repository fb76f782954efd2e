"""Run one pipeline stage through ``hydra.main``, with bad input caught before any output.

The Typer command hands its arguments to Hydra untouched (overrides, ``-m``, ``--cfg job``,
launchers). Before Hydra creates a run directory, the same overrides are composed once with
the Compose API and checked, so that an unknown option or an out-of-range value gets one line
naming the key and what was accepted, exit code 2, and leaves no output behind. A job whose
config was checked there is not checked again; only a sweep's grid points beyond those composed
(see :func:`_sweep_points`) are checked inside their job.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable

from omegaconf import DictConfig, OmegaConf

from gcpo_cli.errors import GcpoError, require
from gcpo_cli.hydra_configs import config_dir

Task = Callable[[DictConfig], None]
Validator = Callable[[DictConfig], None]


def fail(message: str, code: int = GcpoError.exit_code) -> None:
    """The one-line error and exit code (2: bad input) that every failure the user can act on
    gets."""
    print(f"gcpo: error: {message}", file=sys.stderr)
    raise SystemExit(code)


def _sweep_points(overrides: list[str]) -> list[list[str]]:
    """Override lists that together use every value of every sweep once (for validation).

    Each sweep value is checked with the other sweeps at their first value: linear in the number
    of values, not the size of the grid, yet every value a job will see is composed once.
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    choices = []
    for text, ov in zip(overrides, parsed, strict=True):
        if ov.is_sweep_override():
            prefix = text[: len(text) - len(text.lstrip("+~"))]
            key = ov.get_key_element()
            choices.append([f"{prefix}{key}={v}" for v in ov.sweep_string_iterator()])
        else:
            choices.append([text])
    base = [c[0] for c in choices]
    points = [base]
    for k, values in enumerate(choices):
        points += [base[:k] + [v] + base[k + 1 :] for v in values[1:]]
    return points


def _one_line(exc: Exception) -> str:
    from hydra.errors import MissingConfigException

    if (
        isinstance(exc, MissingConfigException)
        and exc.missing_cfg_file
        and "/" in str(exc.missing_cfg_file)
    ):
        group, _, option = str(exc.missing_cfg_file).rpartition("/")
        options = sorted(exc.options or [])
        return f"unknown option '{option}' for config group '{group}': expected one of {options}"
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    keep = [ln for ln in lines if not re.match(r"(full_key|object_type|reference_type):", ln)]
    return " ".join(keep[:3])


def compose_checked(config_name: str, argv: list[str]) -> list[DictConfig]:
    """Compose what Hydra will compose from ``argv`` (every sweep value of a multirun).

    Empty when Hydra will only print (``--help``, ``--info``).
    """
    from hydra import compose, initialize_config_dir
    from hydra._internal.utils import get_args_parser
    from hydra.core.global_hydra import GlobalHydra

    args, _ = get_args_parser().parse_known_args(argv)
    if args.help or args.hydra_help or args.shell_completion or args.info:
        return []
    overrides = list(args.overrides)
    try:
        points = _sweep_points(overrides) if args.multirun else [overrides]
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            return [compose(config_name=config_name, overrides=p) for p in points]
    except Exception as exc:  # Hydra and OmegaConf raise many types; all are bad input here
        fail(_one_line(exc))
    finally:
        GlobalHydra.instance().clear()
    return []


_DATA_NAMES = ("gen_reference.name", "fit_actuator.name")  # keys that name a file in data/


def check_shared_data(configs: list[DictConfig]) -> None:
    """Jobs of one sweep must not write one file in ``data/`` with different contents."""
    from gcpo_cli.runs import config_digest

    for key in _DATA_NAMES:
        digests: dict[str, set[str]] = {}
        for cfg in configs:
            name = OmegaConf.select(cfg, key)
            if name is not None and name != "auto":
                digests.setdefault(str(name), set()).add(config_digest(cfg))
        for name, found in digests.items():
            if len(found) > 1:
                raise GcpoError(
                    f"config key '{key}' = '{name}': jobs of this sweep with different configs "
                    f"would all write it; expected {key}=auto (one content-addressed file per "
                    "config) or a name that differs per job"
                )


def run_stage(
    config_name: str, prog: str, task: Task, validate: Validator, argv: list[str]
) -> None:
    """Check the input, then run ``task`` as a Hydra app (one job, or one per multirun point)."""
    import hydra

    try:
        configs = compose_checked(config_name, argv)
        for cfg in configs:
            validate(cfg)
        check_shared_data(configs)
    except GcpoError as exc:
        fail(str(exc), exc.exit_code)
    checked = {OmegaConf.to_yaml(cfg) for cfg in configs}

    @hydra.main(config_path=str(config_dir()), config_name=config_name, version_base="1.3")
    def _app(job_cfg: DictConfig) -> None:
        try:
            if OmegaConf.to_yaml(job_cfg) not in checked:  # a grid point not composed above
                validate(job_cfg)
            task(job_cfg)
        except GcpoError as exc:
            fail(str(exc), exc.exit_code)

    sys.argv = [prog, *argv]
    _app()


def resolved(cfg: DictConfig) -> dict:
    return OmegaConf.to_container(cfg, resolve=True)


def require_batch(section: DictConfig, prefix: str) -> None:
    """``<prefix>.num_envs`` >= 1 and ``<prefix>.workers`` in [1, num_envs]."""
    n, w = section.num_envs, section.workers
    require(isinstance(n, int) and n >= 1, f"{prefix}.num_envs", n, "an integer >= 1")
    require(
        isinstance(w, int) and 1 <= w <= n,
        f"{prefix}.workers",
        w,
        f"an integer in [1, {prefix}.num_envs={n}]",
    )
