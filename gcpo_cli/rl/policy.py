"""The actor-critic: observation normaliser, Gaussian policy over joint targets, and a critic
with one value head for the reward and one per kappa-constraint cost.

Sizes default to Hwangbo et al. (2019): tanh MLPs with hidden layers of 256 and 128 units. The
policy's mean is an offset from the nominal joint positions, so a fresh policy (orthogonal
initialisation, small output gain) stands, and its output is directly comparable with the
reference controller's joint targets a*. The log-std is a state-independent parameter.
"""

from __future__ import annotations

import math

import torch
from torch import nn


class RunningNorm(nn.Module):
    """Running mean and variance of the observations (saved with the policy), clipped output."""

    def __init__(self, dim: int, clip: float = 10.0) -> None:
        super().__init__()
        self.clip = clip
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("var", torch.ones(dim))
        self.register_buffer("count", torch.tensor(1e-4))

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        """Merge the batch statistics (parallel algorithm of Chan et al.)."""
        mean, var, n = x.mean(0), x.var(0, unbiased=False), x.shape[0]
        delta, total = mean - self.mean, self.count + n
        self.mean += delta * n / total
        self.var.copy_(
            (self.var * self.count + var * n + delta**2 * self.count * n / total) / total
        )
        self.count.copy_(total)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.clamp((x - self.mean) / torch.sqrt(self.var + 1e-8), -self.clip, self.clip)


def mlp(sizes: list[int], out_gain: float) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-2], sizes[1:-1], strict=True):
        layers += [nn.Linear(a, b), nn.Tanh()]
    layers.append(nn.Linear(sizes[-2], sizes[-1]))
    for k, layer in enumerate(m for m in layers if isinstance(m, nn.Linear)):
        last = k == len(sizes) - 2
        nn.init.orthogonal_(layer.weight, out_gain if last else math.sqrt(2))
        nn.init.zeros_(layer.bias)
    return nn.Sequential(*layers)


class ActorCritic(nn.Module):
    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        n_costs: int,
        action_offset: torch.Tensor,
        actor_hidden: list[int],
        critic_hidden: list[int],
        init_std: float,
    ) -> None:
        super().__init__()
        self.norm = RunningNorm(obs_dim)
        self.actor = mlp([obs_dim, *actor_hidden, act_dim], out_gain=0.01)
        self.critic = mlp([obs_dim, *critic_hidden, 1 + n_costs], out_gain=1.0)
        self.log_std = nn.Parameter(torch.full((act_dim,), math.log(init_std)))
        self.register_buffer("action_offset", action_offset.clone().float())

    def mean(self, obs: torch.Tensor) -> torch.Tensor:
        """The deterministic action (joint targets, rad): what is deployed and exported."""
        return self._action(self.norm(obs))

    def _action(self, normalised: torch.Tensor) -> torch.Tensor:
        return self.action_offset + self.actor(normalised)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.mean(obs)

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Normal:
        return torch.distributions.Normal(self.mean(obs), self.log_std.exp())

    def values(self, obs: torch.Tensor) -> torch.Tensor:
        """(B, 1 + n_costs): the reward value, then one value per constraint cost."""
        return self.critic(self.norm(obs))

    def heads(self, obs: torch.Tensor) -> tuple[torch.distributions.Normal, torch.Tensor]:
        """``distribution`` and ``values`` of the same states, normalised once (the PPO loss
        needs both on every minibatch)."""
        x = self.norm(obs)
        return torch.distributions.Normal(self._action(x), self.log_std.exp()), self.critic(x)
