"""How ``gcpo gen-reference`` perturbs its teacher while the clean action stays the label.

Each perturbation puts states into D that a clone's own errors, or the paper's test conditions,
lead to, and the teacher's correction there is the label (DART, Laskey et al. 2017): noise on the
executed targets (:class:`ActionNoise`), late drives (:func:`delays`, ``gen_reference.delay_ms``)
and a weakened drive (:class:`WeakDrives`). A clone of nominal data fell under control delays and
a weak knee that its teacher rode out. Recorded with the delays it rode them out too
(BENCHMARKS.md "Learning", 2026-12-22); with four weak drives, none of them the evaluated knee,
it still fell with the weak knee, and with each of the twelve weak in one environment
(``experiment=reference_robust``) its hCPPO policies walked through it (2026-12-24).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcpo_cli.errors import require
from gcpo_cli.robot.names import JOINT_NAMES


@dataclass(frozen=True)
class ActionNoise:
    """DART's injected noise: N(0, std_i²) per joint target, std_i set per environment by
    ``spread`` (``constant``: every environment at ``std``; ``linear``: from 0 in the first
    environment to ``std`` in the last, so the data mixes clean and perturbed runs), redrawn
    every ``hold_steps`` control steps and held in between. Every key required
    (conf/gen_reference.yaml holds the values)."""

    std: float
    spread: str
    hold_steps: int

    def __post_init__(self) -> None:
        require(self.std >= 0, "gen_reference.action_noise.std", self.std, "a std >= 0 rad")
        require(
            self.spread in ("constant", "linear"),
            "gen_reference.action_noise.spread",
            self.spread,
            "constant or linear",
        )
        require(
            isinstance(self.hold_steps, int) and self.hold_steps >= 1,
            "gen_reference.action_noise.hold_steps",
            self.hold_steps,
            "an integer >= 1",
        )

    def stds(self, n: int) -> np.ndarray:
        """(n, 1) the noise std of each environment."""
        if self.spread == "linear" and n > 1:
            return (self.std * np.arange(n) / (n - 1))[:, None]
        return np.full((n, 1), self.std)


class NoiseInjector:
    """The executed targets a* + noise of :class:`ActionNoise`, drawn from its own stream."""

    def __init__(self, p: ActionNoise, n: int, seed: int) -> None:
        self.p, self.std = p, p.stds(n)
        self.rng = np.random.default_rng(np.random.SeedSequence([seed, 0xDA27]))
        self.noise = np.zeros((n, 12))
        self.t = 0

    def __call__(self, action: np.ndarray) -> np.ndarray:
        if self.p.std == 0:
            return action
        if self.t % self.p.hold_steps == 0:
            self.noise = self.rng.standard_normal(self.noise.shape) * self.std
        self.t += 1
        return action + self.noise


def delays(delay_ms: float, n: int) -> np.ndarray:
    """(n,) each environment's largest control delay: from 0 in the first to ``delay_ms`` in the
    last, so that the data mixes prompt and late drives (the delay drawn from U[0, d] ms at every
    step, as the paper's delay experiment and ``gcpo evaluate scenario=delay`` apply it)."""
    return delay_ms * np.arange(n) / max(n - 1, 1)


@dataclass(frozen=True)
class WeakDrives:
    """One drive at ``gain`` times its position gain in each of the first ``round(share · N)``
    environments, as ``gcpo evaluate scenario=weak_actuator`` weakens one (the paper's k_p 24 of
    48: 0.5). The drives are taken in turn from a seeded permutation of the twelve, so that
    several environments weaken different legs and joints; which one is weak in which environment
    goes into the dataset's sidecar. The first environments are the weak ones so that, with
    ``delay_ms``, they are the prompt ones (the delays grow towards the last). Every key required
    (conf/gen_reference.yaml holds the values)."""

    share: float
    gain: float

    def __post_init__(self) -> None:
        ok = 0.0 <= self.share <= 1.0
        require(ok, "gen_reference.weak_drives.share", self.share, "a share in [0, 1] (0: off)")
        ok = 0.0 < self.gain <= 10.0
        require(ok, "gen_reference.weak_drives.gain", self.gain, "a gain factor in (0, 10]")

    def drives(self, n: int, seed: int) -> list[str | None]:
        """The weakened drive of each of ``n`` environments (None: all nominal)."""
        order = np.random.default_rng([seed, 0x3EA4]).permutation(len(JOINT_NAMES))
        weak = int(round(self.share * n))
        return [JOINT_NAMES[order[i % len(order)]] if i < weak else None for i in range(n)]

    def gain_scales(self, n: int, seed: int, base: list | None) -> np.ndarray | None:
        """(n, 12) position-gain factors over ``base`` (the actuator's own
        ``position_gain_scale``, 12 factors or None); None when no drive is weakened."""
        names = self.drives(n, seed)
        if not any(names):
            return None
        scale = np.tile(np.ones(12) if base is None else np.asarray(base, float), (n, 1))
        for i, name in enumerate(names):
            if name is not None:
                scale[i, JOINT_NAMES.index(name)] *= self.gain
        return scale
