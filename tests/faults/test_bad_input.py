"""Bad input to every stage: one line naming the key, file or value and what was expected, exit
code 2, and nothing left in outputs/ or data/. Inputs are made in the test's working directory."""

from __future__ import annotations

import os
import pickle
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from faultlib import assert_one_line_error, gcpo, outputs_left, tiny_checkpoint
from omegaconf import OmegaConf

from gcpo_cli.env.factory import env_config
from gcpo_cli.hydra_configs import compose
from gcpo_cli.reference.dataset import columns, write_dataset
from gcpo_cli.robot import JOINT_NAMES

# the trot controller options on disk (conf/controller/policy.yaml is the policy's entry)
CONTROLLERS = {p.stem for p in (Path(__file__).parents[2] / "conf/controller").glob("*.yaml")}
CONTROLLERS.discard("policy")
EVALUATE = ("evaluate", "debug=smoke", "actuator=pd")
GCPO_TRAIN = ("train", "debug=smoke", "algo=gcpo", "actuator=pd")


class RunsCode:
    """A pickle that would create a file when loaded, were it loaded with full pickle."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _checkpoint(cwd: Path, kind: str) -> Path:
    path = cwd / f"{kind}.pt"
    if kind == "truncated":
        whole = tiny_checkpoint(cwd / "whole.pt").read_bytes()
        path.write_bytes(whole[: len(whole) // 2])
    elif kind == "other_robot":
        tiny_checkpoint(path, foot_radius=0.05)
    elif kind == "other_layout":
        payload = torch.load(tiny_checkpoint(path), weights_only=True)
        payload["info"]["obs_layout"] = ["x"] * 120
        torch.save(payload, path)
    elif kind == "text":
        path.write_text("not a checkpoint at all\n")
    elif kind == "foreign":
        torch.save({"weights": torch.zeros(3)}, path)
    elif kind == "pickle":  # a plain pickle
        path.write_bytes(pickle.dumps(RunsCode(cwd / "pwned")))
    elif kind == "torch_pickle":  # the same object through torch.save (a zip, as checkpoints are)
        torch.save({"format": "gcpo-checkpoint/1", "trainer": RunsCode(cwd / "pwned")}, path)
    return path


def _reference(cwd: Path, damage: str) -> Path:
    """A valid dataset for train's robot, then one thing wrong with it."""
    n = 50
    table = pd.DataFrame(np.zeros((n, len(columns())), np.float32), columns=columns())
    table["time_s"] = np.arange(n) * 0.0025
    digest = env_config(compose("train", ["actuator=pd"])).robot.digest()
    if damage == "missing":
        table = table.drop(columns=["joint_velocity_t-0_LF_HAA"])
    elif damage == "renamed":
        table = table.rename(columns={"target_LF_HAA": "action_LF_HAA"})
    elif damage == "nan":
        table.loc[7, "target_RH_KFE"] = np.nan
    elif damage == "time":
        table.loc[20, "time_s"] = 0.01
    path = cwd / f"ref_{damage}.parquet"
    if damage in ("missing", "renamed"):  # write_dataset itself refuses a wrong layout
        table.to_parquet(path)
        path.with_suffix(".json").write_text(f'{{"robot_digest": "{digest}"}}')
    else:
        write_dataset(path, table, {"robot_digest": digest})
    return path


def _drive_log(cwd: Path, damage: str) -> Path:
    t = np.arange(40) * 0.0025
    rows = [
        {
            "time_s": s,
            "joint": j,
            "desired_position": 0.1,
            "position": 0.1,
            "velocity": 0.0,
            "torque": 1.0,
        }
        for s in t
        for j in JOINT_NAMES
    ]
    log = pd.DataFrame(rows)
    if damage == "renamed":
        log = log.rename(columns={"torque": "tau"})
    elif damage == "nan":
        log.loc[30, "velocity"] = np.nan
    elif damage == "time":
        log.loc[log.index[(log.joint == "LF_KFE")][10], "time_s"] = 0.0
    elif damage == "empty":  # the header alone: no joint at all
        log = log.iloc[:0]
    elif damage == "unknown":
        log.loc[17, "joint"] = "LF_KNEE"
    path = cwd / f"log_{damage}.csv"
    log.to_csv(path, index=False)
    return path


CASES = {
    # config: unknown option / group value, wrong type, out of range
    "unknown group value": (
        ("train", "algo=nope"),
        "unknown option 'nope' for config group 'algo'",
    ),
    "unknown key": (("train", "train.no_such_key=1"), "train.no_such_key"),
    # a parameter dataclass's group (no defaults in code: the YAML holds them)
    "key of a parameter group removed": (
        ("train", "actuator=pd", "~algo.ppo.gamma"),
        "algo.ppo.gamma",
    ),
    "unknown key of a parameter group": (
        ("gen-reference", "actuator=sea", "+controller.raibert_gian=0.1"),
        "controller.raibert_gian",
    ),
    "wrong type": (("train", "debug=smoke", "actuator=pd", "train.num_envs=abc"), "train.num_envs"),
    "negative guided observation noise": (
        (*GCPO_TRAIN, "algo.guided.obs_noise=-0.1"),
        "config key 'algo.guided.obs_noise' = -0.1: expected >= 0 (0: off)",
    ),
    "guided observation noise without the randomisation's": (
        (*GCPO_TRAIN, "randomization=none", "algo.guided.obs_noise=0.3"),
        "config key 'algo.guided.obs_noise' = 0.3: expected 0 when the randomisation's",
    ),
    "hard-loop guidance above 1": (
        (*GCPO_TRAIN, "algo.schedule.hard_alpha=1.5"),
        "config key 'algo.schedule.hard_alpha' = 1.5: expected in [0, 1] (0: off)",
    ),
    "negative step time": (
        ("train", "debug=smoke", "actuator=pd", "sim.control_dt=-0.0025"),
        "sim.control_dt",
    ),
    "noise scale above 1": (
        ("rollout", "randomization=paper", "randomization.noise_scale=1.5"),
        "randomization.noise_scale",
    ),
    "randomisation bounds reversed": (
        ("rollout", "randomization=paper", "randomization.gravity.range=[1.05,0.95]"),
        "randomization.gravity.range",
    ),
    # checkpoints
    "truncated checkpoint": ((*EVALUATE, "checkpoint={truncated}"), "not a readable torch"),
    "checkpoint of another robot": ((*EVALUATE, "checkpoint={other_robot}"), "different robot"),
    "checkpoint of another layout": (
        (*EVALUATE, "checkpoint={other_layout}"),
        "different observation layout",
    ),
    "text file as checkpoint": ((*EVALUATE, "checkpoint={text}"), "not a readable torch"),
    "torch file, not gcpo": ((*EVALUATE, "checkpoint={foreign}"), "not a gcpo training checkpoint"),
    "pickle that runs code": ((*EVALUATE, "checkpoint={pickle}"), "not a readable torch"),
    "checkpoint that runs code": (
        (*EVALUATE, "checkpoint={torch_pickle}"),
        "refused by torch.load(weights_only=True): it names Python code to run",
    ),
    "resume from a truncated checkpoint": (
        ("train", "debug=smoke", "actuator=pd", "resume={truncated_run}"),
        "not a readable torch",
    ),
    # reference datasets
    "reference: missing column": (
        (*GCPO_TRAIN, "train.reference={ref_missing}"),
        "missing ['joint_velocity_t-0_LF_HAA']",
    ),
    "reference: renamed column": (
        (*GCPO_TRAIN, "train.reference={ref_renamed}"),
        "missing ['target_LF_HAA']",
    ),
    "reference: NaN": ((*GCPO_TRAIN, "train.reference={ref_nan}"), "contains NaN or Inf"),
    "reference: time goes back": (
        (*GCPO_TRAIN, "train.reference={ref_time}"),
        "row 21, column 'time_s': time does not increase",
    ),
    # drive logs
    "drive log: renamed column": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs={log_renamed}"),
        "missing column(s) torque",
    ),
    "drive log: NaN": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs={log_nan}"),
        "row 31, column 'velocity'",
    ),
    "drive log: time goes back": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs={log_time}"),
        "time does not increase for LF_KFE",
    ),
    "drive log: no joint's samples": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs={log_empty}"),
        "log_empty.csv: row 1, column 'joint': no samples",
    ),
    "drive log: unknown joint": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs={log_unknown}"),
        "log_unknown.csv: row 18, column 'joint': 'LF_KNEE' is not one of",
    ),
    "drive logs: empty list": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs=[]"),
        "fit_actuator.logs: [], expected a drive log's path or a non-empty list",
    ),
    "drive logs: the second one broken": (
        ("fit-actuator", "debug=smoke", "fit_actuator.logs=[{log_fine},{log_nan}]"),
        "log_nan.csv: row 31, column 'velocity'",
    ),
    # render and the training logger
    "render: unknown agent": (
        ("render", "debug=smoke", "actuator=pd", "render.agents=[walker]"),
        "config key 'render.agents' = 'walker': expected one of "
        f"{['policy', *sorted(CONTROLLERS)]}",
    ),
    "render: the policy without a checkpoint": (
        ("render", "debug=smoke", "actuator=pd"),
        "config key 'checkpoint' = None: expected a train run directory or .pt file",
    ),
    "render: a frame rate that is no divisor of 400 Hz": (
        ("render", "debug=smoke", "actuator=pd", "render.agents=[trot]", "render.fps=30"),
        "config key 'render.fps' = 30",
    ),
    "render: an odd width": (
        ("render", "debug=smoke", "actuator=pd", "render.agents=[trot]", "render.width=161"),
        "config key 'render.width' = 161: expected an even number",
    ),
    "render: a command without its duration": (
        (
            "render",
            "debug=smoke",
            "actuator=pd",
            "render.agents=[trot]",
            "render.commands=[[1,0,0]]",
        ),
        "config key 'render.commands'",
    ),
    "train: unknown logger": (
        ("train", "debug=smoke", "actuator=pd", "algo=ppo", "train.logger=wandb"),
        "config key 'train.logger' = 'wandb': expected one of ['csv', 'tensorboard']",
    ),
    # plot and reproduce
    "plot: run without traces": (("plot", "kde", "{evaluate_stub}"), "traces.parquet"),
    "plot: run without metrics": (("plot", "curves", "{train_stub}"), "metrics.csv"),
    "reproduce: unknown experiment": (("reproduce", "nope"), "unknown experiment 'nope'"),
}


def _inputs(cwd: Path, args: tuple[str, ...]) -> tuple[str, ...]:
    made = {}
    for key in re.findall(r"\{(\w+)\}", " ".join(args)):
        if key.startswith("ref_"):
            made[key] = _reference(cwd, key[4:])
        elif key.startswith("log_"):
            made[key] = _drive_log(cwd, key[4:])
        elif key.endswith("_stub"):  # a run directory with its config and nothing else
            stage = key.removesuffix("_stub")
            made[key] = cwd / key
            (made[key] / "policy").mkdir(parents=True)
            cfg = compose(
                stage, ["actuator=pd", "checkpoint=x.pt"][: 2 if stage == "evaluate" else 1]
            )
            (made[key] / "resolved_config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
        elif key == "truncated_run":
            (cwd / "run" / "checkpoints").mkdir(parents=True)
            path = _checkpoint(cwd, "truncated")
            path.rename(cwd / "run" / "checkpoints" / "last.pt")
            made[key] = cwd / "run"
        else:
            made[key] = _checkpoint(cwd, key)
    return tuple(a.format(**made) for a in args)


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_gets_one_line_exit_2_and_leaves_nothing(case, tmp_path):
    args, needle = CASES[case]
    res = gcpo(*_inputs(tmp_path, args), cwd=tmp_path)
    assert_one_line_error(res, needle)
    assert not outputs_left(tmp_path), outputs_left(tmp_path)
    assert not (tmp_path / "pwned").exists()  # the pickle's code never ran
