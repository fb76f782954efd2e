"""``gcpo env-info``: the robot, the observation and action layout, and the resolved config."""

from __future__ import annotations

import numpy as np
from omegaconf import DictConfig, OmegaConf
from rich.console import Console
from rich.table import Table

from gcpo_cli.env.factory import env_config
from gcpo_cli.env.layout import OBS_BLOCKS, obs_slices
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES, REWARD_NAMES, EnvConfig
from gcpo_cli.hydra_app import resolved
from gcpo_cli.robot import JOINT_NAMES, LINK_NAMES, to_urdf
from gcpo_cli.runs import atomic_write, run_dir, save_config, write_json


def validate(cfg: DictConfig) -> None:
    env_config(resolved(cfg))


def run(cfg: DictConfig) -> None:
    env = env_config(resolved(cfg))
    out = run_dir()
    console = Console()
    console.print(_robot_table(env))
    console.print(_layout_table(env))
    console.print(
        f"[bold]Action[/]: 12 desired joint positions {list(JOINT_NAMES)}, "
        f"every {env.control_dt * 1e3:.2f} ms, actuator {_actuator(env.actuator)}, "
        f"torques clipped to +-{env.torque_limit} Nm"
    )
    console.print(
        f"[bold]Reward terms[/]: {dict(zip(REWARD_NAMES, env.reward_coefs.tolist(), strict=True))}"
    )
    console.print(f"[bold]kappa costs[/] (info['costs']): {list(KAPPA_NAMES)}")
    console.print(f"[bold]eta terminations[/] (info['eta']): {list(ETA_NAMES)}")
    console.print("[bold]Resolved config[/]:")
    console.print(OmegaConf.to_yaml(cfg, resolve=True), markup=False, highlight=False)

    urdf = to_urdf(env.robot)
    atomic_write(out / "robot.urdf", lambda p: p.write_text(urdf))
    save_config(cfg, out)
    write_json(
        out / "summary.json",
        {
            "stage": "env-info",
            "seed": cfg.seed,
            "robot": env.robot.spec["name"],
            "robot_digest": env.robot.digest(),
            "total_mass_kg": env.robot.total_mass,
            "nominal_base_height_m": env.robot.nominal_base_height,
            "nominal_feet_base_frame_m": env.robot.nominal_feet,
            "obs_dim": sum(n for _, n in OBS_BLOCKS),
            "obs_blocks": {k: [s.start, s.stop] for k, s in obs_slices().items()},
            "action_dim": len(JOINT_NAMES),
            "joint_names": list(JOINT_NAMES),
            "cost_names": list(KAPPA_NAMES),
            "eta_names": list(ETA_NAMES),
        },
    )
    console.print(f"wrote {out / 'summary.json'} and {out / 'robot.urdf'}")


def _robot_table(env: EnvConfig) -> Table:
    robot = env.robot
    table = Table(
        title=f"{robot.spec['name']}: {robot.total_mass:.2f} kg, nominal base height "
        f"{robot.nominal_base_height:.3f} m"
    )
    for col in ("link", "mass [kg]", "centre of mass [m]"):
        table.add_column(col)
    for i, name in enumerate(LINK_NAMES):
        table.add_row(name, f"{robot.mass(i):.3f}", np.array2string(robot.com(i), precision=4))
    return table


def _layout_table(env: EnvConfig) -> Table:
    std = env.randomization.obs_std
    table = Table(title="Observation (109)")
    for col in ("block", "indices", "noise std (x s_c)"):
        table.add_column(col)
    for name, sl in obs_slices().items():
        noise = "off" if std is None else f"{std[sl.start]:g}"
        table.add_row(name, f"{sl.start}..{sl.stop - 1}", noise)
    return table


def _actuator(act: dict) -> str:
    if act["type"] == "net":
        return f"network {act['path']}"
    kind = "ideal PD" if act["type"] == "pd" else "series-elastic drive"
    return f"{kind} kp={act['kp']} kd={act['kd']}"
