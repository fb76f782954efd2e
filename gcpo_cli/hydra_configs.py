"""Where the Hydra configs live, composing them outside the CLI (tests, gymnasium.make), and
the parameter dataclasses built from their groups."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TypeVar

from omegaconf import DictConfig

from gcpo_cli.errors import require

T = TypeVar("T")


def config_dir() -> Path:
    """``gcpo_cli/conf`` inside an installed wheel, else the repository's ``conf/``."""
    packaged = Path(__file__).parent / "conf"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parent.parent / "conf"


def project_path(given: str) -> Path | None:
    """An existing file at ``given`` (relative to the working directory), else under the
    project's root (where ``pretrained/`` lives), else None."""
    path = Path(given)
    if path.is_file():
        return path
    candidate = config_dir().parent / path  # the repository, or gcpo_cli/ of an installed wheel
    return candidate if not path.is_absolute() and candidate.is_file() else None


def compose(stage: str = "env_info", overrides: Sequence[str] = ()) -> DictConfig:
    """The config a stage would run with, as ``gcpo <stage> <overrides>`` composes it."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    if GlobalHydra.instance().is_initialized():
        GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        return hydra_compose(config_name=stage, overrides=list(overrides))


def group_option(group: str, option: str, stage: str = "base") -> DictConfig:
    """One option of a config group as a stage would get it (``sim=mujoco`` -> its ``sim``
    section, defaults list applied), also from inside a running stage (compare-sims, render);
    ``stage`` is a primary config whose defaults list holds the group."""
    from hydra import compose as hydra_compose
    from hydra.core.global_hydra import GlobalHydra

    overrides = [f"{group}={option}"]
    if GlobalHydra.instance().is_initialized():  # inside a Hydra job: its search path is ours
        return hydra_compose(config_name=stage, overrides=overrides)[group]
    return compose(stage, overrides)[group]


def from_group(cls: type[T], group: Mapping, key: str) -> T:
    """The dataclass ``cls`` from the config group at ``key``, one field per key. Such dataclasses
    have no defaults (the YAML is the one source of them), so a key missing from the group, or
    one the dataclass does not know, is a config error naming the key."""
    names = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
    unknown = sorted(set(group) - set(names))
    require(not unknown, f"{key}.{unknown[0] if unknown else ''}", None, f"a key among {names}")
    missing = [n for n in names if n not in group]
    require(not missing, f"{key}.{missing[0] if missing else ''}", None, "a value (no default)")
    return cls(**{n: group[n] for n in names})
