"""Control delays as the paper's delay experiment applies them (evaluate; gen-reference records
under them too)."""

from __future__ import annotations

import numpy as np


class DelayLine:
    """Control delays: the action applied at step t is the one sent k_t steps earlier, with
    k_t = round(u / dt), u ~ U[0, d] ms drawn afresh for every instance at every step (the
    paper's protocol; a late command may so overtake an earlier one)."""

    def __init__(self, delay_ms: np.ndarray, dt: float, rng: np.random.Generator) -> None:
        self.delay_ms = np.asarray(delay_ms, dtype=float)
        self.dt_ms = dt * 1000.0
        self.rng = rng
        depth = int(np.rint(self.delay_ms.max(initial=0.0) / self.dt_ms)) + 1
        self.sent = np.zeros((depth, len(self.delay_ms), 12))  # newest first
        self._rows = np.arange(len(self.delay_ms))

    def reset(self, env_ids: np.ndarray, q: np.ndarray) -> None:
        """Before any command, the drives hold the pose they start in."""
        self.sent[:, env_ids] = q

    def __call__(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(applied action (N, 12), delay in steps (N,))."""
        self.sent[1:] = self.sent[:-1]
        self.sent[0] = action
        k = np.rint(self.rng.uniform(0.0, self.delay_ms) / self.dt_ms).astype(int)
        return self.sent[k, self._rows], k
