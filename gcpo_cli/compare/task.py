"""The paper's simulator-comparison task: move forward as fast as feasible.

Paper, "Simulation": the policy reads a 34-dimensional state {base height, base orientation, base
twist, joint states} and outputs 12 joint positions; the reward is
0.3 x forward base velocity - 4e-5 x ||joint torque||^2. The state is a slice of the environment's
109-dimensional observation (joint states = positions and velocities at t; orientation = roll,
pitch, yaw as everywhere in this project: 1 + 3 + 6 + 24 = 34), so it carries the same noise and
the same simulator underneath. The base twist is in the base frame, as in the observation, and
"forward velocity" is its x component.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv, VectorWrapper

from gcpo_cli.env.layout import obs_names, obs_slices

STATE_BLOCKS = ("base_height", "orientation", "linear_velocity", "angular_velocity")
FORWARD_VELOCITY_COEF = 0.3  # per m/s
TORQUE_COEF = 4e-5  # per Nm^2


def state_index() -> np.ndarray:
    """Where the 34 state entries sit in the 109-dimensional observation."""
    s = obs_slices()
    blocks = [np.arange(s[b].start, s[b].stop) for b in (*STATE_BLOCKS, "joint_position")]
    velocity_now = s["joint_velocity"].start + np.arange(12)  # the block is newest first
    return np.concatenate([*blocks, velocity_now])


def state_names() -> list[str]:
    names = obs_names()
    return [names[i] for i in state_index()]


def forward_reward(v_forward: np.ndarray, torque: np.ndarray) -> dict[str, np.ndarray]:
    """The two weighted reward terms, (N,) each; their sum is the reward."""
    return {
        "forward_velocity": FORWARD_VELOCITY_COEF * v_forward,
        "torque": -TORQUE_COEF * np.sum(torque * torque, axis=1),
    }


class ForwardSprint(VectorWrapper):
    """The locomotion environment seen through the comparison task's state and reward.

    Terminations stay the environment's own (falls; the configs switch the eta terms off), so the
    same wrapper works on a batched environment and on one spread over worker processes.
    """

    def __init__(self, env: VectorEnv) -> None:
        super().__init__(env)
        self.index = state_index()
        self.single_observation_space = gym.spaces.Box(
            -np.inf, np.inf, (len(self.index),), np.float32
        )
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, env.num_envs
        )

    def set_curriculum(self, noise_scale: float | None = None, reward_scale: float | None = None):
        self.env.set_curriculum(noise_scale, reward_scale)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        return obs[:, self.index], info

    def step(self, actions: np.ndarray):
        obs, _, terminated, truncated, info = self.env.step(actions)
        terms = forward_reward(info["base_twist"][:, 0], info["torque"])
        info: dict[str, Any] = {**info, "reward_terms": terms}
        if "final_obs" in info:
            info["final_obs"] = info["final_obs"][:, self.index]
        reward = (terms["forward_velocity"] + terms["torque"]).astype(np.float32)
        return obs[:, self.index], reward, terminated, truncated, info
