"""Alg. 1 of the paper, Guided Constrained Policy Optimization, unrolled into a plan.

    for t = 0 .. H_a - 1:
        theta, D = GuidedPolicyUpdate(theta, D, alpha s_max, n_batch)
        theta = PolicyOptimization(theta, n_steps, (1 - alpha) c_max, hard=false)   # aCPPO
        alpha = exp(lambda_d t)
    for t = 0 .. H_h - 1:
        theta = PolicyOptimization(theta, n_steps, c^h_max, hard=true)              # hCPPO

PolicyOptimization(theta, l_episode, it_max, hard) collects l_episode steps in every
environment and updates, until it_max environment steps are done: ceil(it_max / (l_episode N))
policy iterations. Taken literally, alpha is 1 in the first two outer iterations (alpha starts
at 1 and e^(lambda_d 0) = 1), so they are purely supervised; we keep that.
``algo=cppo`` is the same without guidance (alpha = 0), ``algo=ppo`` also without constraints:
its updates are plain PPO in both phases (costs still measured and logged).

Not in the paper: ``hard_alpha`` > 0 puts a guided update of it_max = hard_alpha s_max before
each of gcpo's hCPPO iterations (0: Alg. 1 as written, no guidance in the hard loop). In
aCPPO the guided updates bring a policy that drifted off the teacher's gait back to it; the
hCPPO loop, without them, lost the gait with every teacher tried (BENCHMARKS.md "Learning").
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class AlgParams:
    name: str  # ppo, cppo or gcpo
    outer_iterations: int  # H_a
    c_max: int  # environment steps of PolicyOptimization per outer iteration (times 1 - alpha)
    s_max: int  # reference pairs x rounds of a guided update at alpha = 1 (it_max = alpha s_max)
    lambda_d: float  # alpha = e^(lambda_d t), lambda_d < 0
    hard_iterations: int  # H_h
    c_max_hard: int  # c^h_max
    hard_alpha: float = 0.0  # gcpo: a guided update of hard_alpha s_max before each hCPPO iteration


@dataclass(frozen=True)
class ScheduleStep:
    """One step of the training plan: a guided update or one policy iteration."""

    kind: str  # guided, ppo, acppo or hcppo
    phase: str  # "a" (outer loop) or "h" (hard loop)
    t: int  # outer iteration of its loop
    alpha: float
    it_max: int = 0  # guided: alpha s_max


def plan(p: AlgParams, batch_steps: int) -> list[ScheduleStep]:
    """The whole run as a list of steps; a checkpoint stores the position in it."""
    guided = p.name == "gcpo"
    soft = "ppo" if p.name == "ppo" else "acppo"
    hard = "ppo" if p.name == "ppo" else "hcppo"
    steps: list[ScheduleStep] = []
    alpha = 1.0 if guided else 0.0
    for t in range(p.outer_iterations):
        if guided:
            steps.append(ScheduleStep("guided", "a", t, alpha, int(alpha * p.s_max)))
        for _ in range(math.ceil((1.0 - alpha) * p.c_max / batch_steps)):
            steps.append(ScheduleStep(soft, "a", t, alpha))
        if guided:
            alpha = math.exp(p.lambda_d * t)
    for t in range(p.hard_iterations):
        if guided and p.hard_alpha > 0:
            steps.append(ScheduleStep("guided", "h", t, 0.0, int(p.hard_alpha * p.s_max)))
        for _ in range(math.ceil(p.c_max_hard / batch_steps)):
            steps.append(ScheduleStep(hard, "h", t, 0.0))
    return steps
