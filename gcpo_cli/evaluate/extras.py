"""What some scenarios add to the common tables, named by ``extras:`` in their
``conf/scenario/<name>.yaml``: hooks the evaluate stage calls for every scenario, so that it
tells no scenario apart by its name.

``torque_by_velocity``: the summed joint-torque magnitude binned by measured forward velocity
(paper Fig. torque), ``torque_by_velocity.csv``. ``push_survival``: the survival rate per push
force and duration, ``push_survival.csv``, in summary.json and as the printed table (a 48-variant
grid says it in one table).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from rich.table import Table

from gcpo_cli.errors import require
from gcpo_cli.evaluate import metrics, summaries
from gcpo_cli.evaluate.runner import EpisodeBatch
from gcpo_cli.evaluate.scenario import Scenario
from gcpo_cli.runs import atomic_write


class Extra:
    """Gets every batch of one agent's scenario run, then writes its files; the defaults add
    nothing."""

    def add(self, batch: EpisodeBatch, spawn: int) -> None:
        """One batch's steps (``spawn``: control steps not counted after a (re)spawn)."""

    def write(self, where: Path, variants: pd.DataFrame) -> dict:
        """Its files under ``where``; returns its entries of the scenario's summary.json."""
        return {}

    def table(self, where: Path, agent: str, scenario: Scenario) -> Table | None:
        """The printed table in place of the per-variant one, or None."""
        return None


class TorqueByVelocity(Extra):
    def __init__(self, bin_mps: float) -> None:
        self.bin_mps = bin_mps
        self.parts: list[tuple[np.ndarray, np.ndarray]] = []  # (forward velocity, summed |tau|)

    def add(self, batch: EpisodeBatch, spawn: int) -> None:
        counted = batch.steps["since_spawn"] >= spawn
        counted &= ~metrics.non_finite_episodes(batch.steps)
        summed = np.abs(batch.steps["torque"]).sum(-1)
        self.parts.append((batch.steps["twist"][..., 0][counted], summed[counted]))

    def write(self, where: Path, variants: pd.DataFrame) -> dict:
        if self.parts:
            bins = metrics.torque_by_velocity(
                np.concatenate([v for v, _ in self.parts]),
                np.concatenate([t for _, t in self.parts]),
                self.bin_mps,
            )
            write_csv(where / "torque_by_velocity.csv", bins)
        return {}


class PushSurvival(Extra):
    def write(self, where: Path, variants: pd.DataFrame) -> dict:
        grid = summaries.push_survival(variants)
        write_csv(where / "push_survival.csv", grid.reset_index())
        return {"push_survival": {f"{n:g} N": row.to_dict() for n, row in grid.iterrows()}}

    def table(self, where: Path, agent: str, scenario: Scenario) -> Table:
        grid = pd.read_csv(where / "push_survival.csv").set_index("push_n")
        grid.columns = [f"{float(c):g} s" for c in grid.columns]
        grid.insert(0, "force", [f"{n:g} N" for n in grid.index])
        return summaries.rich_table(grid, f"{agent}: {scenario.title}, survival rate")


NAMES = ("torque_by_velocity", "push_survival")


def check(scenario: Scenario) -> None:
    unknown = [n for n in scenario.extras if n not in NAMES]
    require(not unknown, f"scenarios.{scenario.name}.extras", unknown, f"names among {list(NAMES)}")


def make(scenario: Scenario, torque_bin_mps: float) -> list[Extra]:
    """Fresh hooks for one agent's run of ``scenario``."""
    built = {
        "torque_by_velocity": lambda: TorqueByVelocity(torque_bin_mps),
        "push_survival": PushSurvival,
    }
    return [built[name]() for name in scenario.extras]


def write_csv(path: Path, frame: pd.DataFrame) -> None:
    atomic_write(path, lambda p: frame.to_csv(p, index=False))
