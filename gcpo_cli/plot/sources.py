"""What each figure reads from a run directory, and the error that says which stage writes it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf

from gcpo_cli.errors import GcpoError
from gcpo_cli.evaluate.agents import checkpoint_path
from gcpo_cli.rl.checkpoint import load_checkpoint


def need(path: Path, stage: str, what: str) -> Path:
    """``path`` if it exists, else the one-line error naming the stage that would write it."""
    if not path.exists():
        raise GcpoError(f"plot: '{path}' is missing: {what} comes from '{stage}'")
    return path


def config(run: Path) -> dict:
    cfg = need(run / "resolved_config.yaml", "any gcpo stage", "the run's resolved config")
    return OmegaConf.to_container(OmegaConf.load(cfg), resolve=False)


def train_label(cfg: dict) -> str:
    """How a legend names a training run: its algorithm, simulator and seed."""
    algo = cfg.get("algo", {}).get("name", "?")
    return f"{algo} ({cfg.get('sim', {}).get('backend', '?')}, seed {cfg.get('seed', '?')})"


@dataclass(frozen=True)
class AgentRun:
    """One agent's outputs in an evaluate run directory."""

    run: Path
    agent: str  # "policy" or "trot"
    label: str
    key: str  # colour key: the algorithm, or "trot"

    def folder(self, scenario: str) -> Path:
        return self.run / self.agent / scenario


def evaluate_agents(run: Path) -> list[AgentRun]:
    """The agents of a ``gcpo evaluate`` run, labelled by what they are."""
    cfg = config(run)
    if cfg.get("stage") != "evaluate":
        raise GcpoError(f"plot: '{run}' is not an evaluate run directory (from 'gcpo evaluate')")
    sim = cfg.get("sim", {}).get("backend", "?")
    agents = []
    for agent in [a for a in ("policy", "trot") if (run / a).is_dir()]:  # evaluate's agents
        if agent == "trot":
            agents.append(AgentRun(run, agent, f"trot ({sim})", "trot"))
            continue
        ckpt = Path(str(cfg.get("checkpoint") or ""))
        train_run = ckpt if ckpt.is_dir() else ckpt.parent.parent
        algo, label = "policy", f"policy ({sim})"
        tcfg, shipped = None, checkpoint_path(str(ckpt))
        if (train_run / "resolved_config.yaml").is_file():
            tcfg = config(train_run)
        elif shipped.is_file():  # a shipped checkpoint, no run beside it: the config it holds
            tcfg = load_checkpoint(shipped).get("config")
        if tcfg:
            algo = tcfg.get("algo", {}).get("name", "policy")
            label = f"{algo} ({sim}, seed {tcfg.get('seed', '?')})"
        agents.append(AgentRun(run, agent, label, algo))
    if not agents:
        raise GcpoError(f"plot: '{run}' holds no agent folder: run 'gcpo evaluate' into it")
    return agents


def traces(agent: AgentRun, scenario: str) -> pd.DataFrame:
    path = agent.folder(scenario) / "traces.parquet"
    return pd.read_parquet(need(path, f"gcpo evaluate scenario={scenario}", "the step traces"))


def table(agent: AgentRun, scenario: str, name: str) -> pd.DataFrame:
    path = agent.folder(scenario) / name
    return pd.read_csv(need(path, f"gcpo evaluate scenario={scenario}", name))
