"""What every stage leaves in its run directory: resolved config, seed, summary, atomically."""

from __future__ import annotations

import json
import os
import random
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from gcpo_cli.errors import OutputError


def run_dir() -> Path:
    """The Hydra run directory of the current job."""
    from hydra.core.hydra_config import HydraConfig

    return Path(HydraConfig.get().runtime.output_dir)


SEED_STRIDE = 100_003  # a prime above any count of resets a run makes: no two runs' seeds meet


def stream_seed(seed: int, index: int) -> int:
    """The seed of the ``index``-th environment reset of a run seeded ``seed`` (a training
    iteration): distinct for every (seed, index) pair with index < SEED_STRIDE."""
    return seed * SEED_STRIDE + index


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch = sys.modules.get("torch")  # seeded where a stage uses it, never imported for it
    if torch is not None:
        torch.manual_seed(seed)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a temporary file in the same directory and rename it into place, so that a
    kill, a full disk or a concurrent writer never leaves a half-written file at ``path``."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        os.close(fd)
        write(Path(tmp))
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; give it the usual mode
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise OutputError(path, exc) from exc
        raise


def write_json(path: Path, data: Any) -> None:
    atomic_write(path, lambda p: p.write_text(json.dumps(data, indent=2, default=jsonable) + "\n"))


def jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def config_digest(cfg: DictConfig, exclude: tuple[str, ...] = ()) -> str:
    """12 hex digits of the SHA-256 of the resolved config (Hydra's own node and ``exclude``
    left out): the same settings give the same name on any machine, different ones never do."""
    import hashlib

    plain = OmegaConf.to_container(cfg, resolve=True)
    for key in ("hydra", *exclude):
        plain.pop(key, None)
    text = json.dumps(plain, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def data_name(cfg: DictConfig, name: str, stem: str) -> str:
    """The file stem a stage writes in ``data/``: ``name``, or for ``auto`` ``<stem>-<digest>``
    (content-addressed), so that parallel jobs with different configs never share a file."""
    return f"{stem}-{config_digest(cfg, exclude=('reproduce',))}" if name == "auto" else name


def save_config(cfg: DictConfig, out: Path) -> None:
    """The fully resolved config (seed included) beside the stage's outputs."""
    text = OmegaConf.to_yaml(cfg, resolve=True)
    atomic_write(out / "resolved_config.yaml", lambda p: p.write_text(text))
