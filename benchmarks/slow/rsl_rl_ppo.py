"""rsl_rl's PPO (``rsl-rl-lib``, benchmark-only) on the learning benchmark's environment.

The peer baseline a user would pick instead of our PPO: the same ``gcpo/ANYmalVelocity-v0``
batched environment composed with ``experiment=walk`` (forward 0-0.8 m/s, the actuator network,
the paper's randomisation and constraints; η terminations end episodes, time limits bootstrap
through rsl_rl's ``time_outs``), the same budget, seed, network sizes (tanh 256-128), initial
std 0.1 and γ, λ; rsl_rl's own PPO (adaptive learning rate, clipped value loss) and its own
observation normalisation. The actor outputs offsets from the nominal joint positions (as ours
does, and as legged_gym scales its actions). Every 5 iterations the same deterministic
evaluation as ``gcpo train`` (:class:`gcpo_cli.rl.evaluation.PeriodicEvaluation`) goes into
``<out>/metrics.csv``. At the end the policy is written as a gcpo checkpoint
(``<out>/checkpoints/best.pt`` of the best evaluation) so that ``gcpo evaluate`` runs it; the
conversion is checked to reproduce rsl_rl's actions (exactly for normalised inputs within our
normaliser's clip of +-10 standard deviations; rsl_rl does not clip).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict

from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.layout import obs_names
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose
from gcpo_cli.rl.checkpoint import build_policy, save_checkpoint
from gcpo_cli.rl.evaluation import EvalParams, PeriodicEvaluation
from gcpo_cli.runs import stream_seed


class GcpoVecEnv:
    """rsl_rl's VecEnv interface over the project's batched environment."""

    def __init__(self, plain: dict, num_envs: int, workers: int, seed: int) -> None:
        self.env = make_vector_env(num_envs, plain, workers=workers)
        self.cfg = plain
        self.num_envs = num_envs
        self.num_actions = 12
        self.device = "cpu"
        self.max_episode_length = int(plain["task"]["max_episode_steps"])
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.nominal = torch.as_tensor(env_config(plain).robot.nominal_q, dtype=torch.float32)
        obs, _ = self.env.reset(seed=seed)
        self._obs = torch.as_tensor(obs)

    def get_observations(self) -> TensorDict:
        return TensorDict({"policy": self._obs}, batch_size=[self.num_envs])

    def step(self, actions: torch.Tensor):
        target = (actions + self.nominal).numpy()
        obs, reward, terminated, truncated, _ = self.env.step(target)
        self._obs = torch.as_tensor(obs)
        done = terminated | truncated
        self.episode_length_buf += 1
        self.episode_length_buf[torch.as_tensor(done)] = 0
        extras = {"time_outs": torch.as_tensor(truncated)}
        return (
            self.get_observations(),
            torch.as_tensor(reward),
            torch.as_tensor(done),
            extras,
        )

    def close(self) -> None:
        self.env.close()


class _Mean:
    """``.mean(obs)`` of rsl_rl's inference policy, for PeriodicEvaluation."""

    def __init__(self, policy, nominal: torch.Tensor) -> None:
        self.policy, self.nominal = policy, nominal

    def mean(self, obs: torch.Tensor) -> torch.Tensor:
        return self.policy(TensorDict({"policy": obs}, batch_size=[len(obs)])) + self.nominal


def to_gcpo(actor, nominal: np.ndarray, arch: dict):
    """Our ActorCritic with rsl_rl's actor: the same linear layers, its normaliser's mean and
    variance, and the nominal offset (the critic is left untrained: evaluation never uses it)."""
    policy = build_policy(arch, nominal)
    ours = [m for m in policy.actor if isinstance(m, torch.nn.Linear)]
    theirs = [m for m in actor.mlp.modules() if isinstance(m, torch.nn.Linear)]
    assert len(ours) == len(theirs)
    with torch.no_grad():
        for a, b in zip(ours, theirs, strict=True):
            a.weight.copy_(b.weight)
            a.bias.copy_(b.bias)
        norm = actor.obs_normalizer  # rsl_rl: (x - mean) / (std + eps); ours: / sqrt(var + 1e-8)
        policy.norm.mean.copy_(norm._mean.reshape(-1))
        policy.norm.var.copy_((norm._std.reshape(-1) + norm.eps) ** 2 - 1e-8)
    return policy


def main() -> None:
    from rsl_rl.runners import OnPolicyRunner

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--net", type=Path, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--budget", type=int, default=2_000_000)
    parser.add_argument("--experiment", default="walk", help="the train experiment it runs")
    parser.add_argument("--sim", default="pybullet", help="the engine (sim=...)")
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    composed = compose(
        "train",
        [
            f"experiment={args.experiment}",
            "algo=ppo",
            f"actuator.path={args.net}",
            f"seed={args.seed}",
            f"sim={args.sim}",
        ],
    )
    plain = resolved(composed)
    t, a = composed.train, composed.algo
    env = GcpoVecEnv(plain, int(t.num_envs), int(t.workers), stream_seed(args.seed, 0))
    cfg = {
        "num_steps_per_env": int(t.n_steps),
        "save_interval": 10**9,
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "multi_gpu": None,
        "check_for_nan": True,
        "algorithm": {
            "class_name": "PPO",
            "num_learning_epochs": int(a.ppo.epochs),
            "num_mini_batches": int(a.ppo.minibatches),
            "clip_param": float(a.ppo.clip),
            "gamma": float(a.ppo.gamma),
            "lam": float(a.ppo.lam),
            "value_loss_coef": 1.0,
            "entropy_coef": 0.0,
            "learning_rate": 1e-3,
            "max_grad_norm": 1.0,
            "schedule": "adaptive",
            "desired_kl": 0.01,
        },
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": list(composed.policy.actor_hidden),
            "activation": "tanh",
            "obs_normalization": True,
            "distribution_cfg": {
                "class_name": "GaussianDistribution",
                "init_std": float(composed.policy.init_std),
            },
        },
        "critic": {
            "class_name": "MLPModel",
            "hidden_dims": list(composed.policy.critic_hidden),
            "activation": "tanh",
            "obs_normalization": True,
        },
    }
    runner = OnPolicyRunner(env, cfg, log_dir=None, device="cpu")
    e = dict(composed.train.eval)
    e["commands"] = tuple(tuple(float(x) for x in c) for c in e["commands"])
    evaluation = PeriodicEvaluation(plain, EvalParams(**e))
    per_iteration = int(t.num_envs) * int(t.n_steps)
    iterations = args.budget // per_iteration
    rows: list[dict] = []
    best: dict = {"score": -np.inf, "state": None}
    start = time.perf_counter()

    def after(r, it, losses, stats) -> None:
        row = {"iteration": it + 1, "env_steps": (it + 1) * per_iteration}
        row["wall_s"] = time.perf_counter() - start
        row.update({f"loss_{k}": float(v) for k, v in losses.items()})
        if (it + 1) % int(e["every"]) == 0 or it + 1 == iterations:
            policy = r.get_inference_policy()
            row.update(evaluation(_Mean(policy, env.nominal)))
            r.alg.train_mode()
            score = -row["eval_rms_forward_max"] - 1e3 * row["eval_falls"]
            if score > best["score"]:
                state = {k: v.detach().clone() for k, v in r.alg.actor.state_dict().items()}
                best.update(score=score, state=state)
        rows.append(row)
        args.out.mkdir(parents=True, exist_ok=True)
        pd.DataFrame(rows).to_csv(args.out / "metrics.csv", index=False)

    runner.iteration_callbacks.append(after)
    runner.learn(iterations)
    env.close()
    evaluation.close()
    arch = {**OmegaConf.to_container(composed.policy, resolve=True), "obs_dim": 109}
    nominal = env_config(plain).robot.nominal_q
    actor = runner.alg.actor
    actor.load_state_dict(best["state"])
    actor.eval()
    policy = to_gcpo(actor, nominal, arch)
    norm = actor.obs_normalizer  # probes within our clip of 10 normalised units
    probe = norm._mean.reshape(-1) + 2.0 * torch.randn(64, 109) * norm._std.reshape(-1)
    with torch.no_grad():
        theirs = actor(TensorDict({"policy": probe}, batch_size=[64])) + env.nominal
        torch.testing.assert_close(policy.mean(probe), theirs, rtol=1e-4, atol=1e-5)
    info = {"obs_layout": obs_names(), "robot_digest": env_config(plain).robot.digest()}
    info["source"] = "rsl_rl PPO (benchmarks/slow/rsl_rl_ppo.py), converted"
    save_checkpoint(
        args.out / "checkpoints" / "best.pt", {"policy": policy.state_dict()}, arch, plain, info
    )


if __name__ == "__main__":
    main()
