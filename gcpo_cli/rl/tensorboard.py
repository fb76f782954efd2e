"""``train.logger=tensorboard``: every ``metrics.csv`` row also as TensorBoard scalars.

metrics.csv stays the record; the event files (``<run>/tensorboard``) are for watching a run.
A column's tag is ``<group>/<column>``, its group the first of :data:`GROUPS` it matches; the
x-axis is the plan step (``plan_index``: one guided update or policy iteration each), because
guided updates take no environment steps and would pile up on one ``env_steps`` value (which is
logged as ``train/env_steps``). NaN cells (a column a step does not have) are not written.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gcpo_cli.errors import GcpoError

# (group, column names and name prefixes): the first match wins, so timing's exact names come
# before eval's prefix (eval_s is a timing)
GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("timing", ("steps_per_s", "wall_s", "collect_s", "update_s", "eval_s")),
    ("eval", ("eval_",)),
    ("curriculum", ("alpha", "noise_scale", "reward_scale", "imitation_weight")),
    ("rewards", ("reward_", "discounted_return")),
    ("tracking", ("tracking_",)),
    (
        "costs",
        ("cost_", "limit_", "zeta_", "violation_rate_", "eta_", "terminations", "hcppo_step"),
    ),
    (
        "losses",
        ("loss", "surrogate", "penalty", "value_loss", "entropy", "approx_kl", "clip_fraction"),
    ),
    ("guided", ("guided_",)),
)


def tag(column: str) -> str:
    for group, names in GROUPS:
        if any(column == n or (n.endswith("_") and column.startswith(n)) for n in names):
            return f"{group}/{column}"
    return f"train/{column}"


def require_tensorboard() -> None:
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        raise GcpoError(
            "train.logger: 'tensorboard' needs the tensorboard package: "
            "pip install 'gcpo[tensorboard]' (or train.logger=csv)"
        ) from None


class TensorBoardLog:
    """Writes rows as they come, flushed after each, so a running TensorBoard sees every step."""

    def __init__(self, logdir: Path) -> None:
        require_tensorboard()
        from torch.utils.tensorboard import SummaryWriter

        self.writer = SummaryWriter(log_dir=str(logdir))

    def __call__(self, row: dict) -> None:
        step = int(row["plan_index"])
        for column, value in row.items():
            if isinstance(value, bool | int | float | np.number | np.bool_):
                number = float(value)
                if not math.isnan(number):
                    self.writer.add_scalar(tag(column), number, global_step=step)
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()
