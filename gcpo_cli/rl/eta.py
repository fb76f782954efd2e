"""The paper's treatment of no-go (eta) terminations in the collected samples.

"Upon violations of these constraints we terminate the training episode, and disregard the
training steps that may have been explored between kappa-constraint and eta-constraint
violations and add a negative terminal reward to the last training step in the reformatted
episode samples." Our reading: walk back from the terminating step over the unbroken run of
steps that violate a kappa-constraint (at most ``max_discard`` steps, never past the episode's
first step); those steps are dropped, and the step before them becomes the episode's terminal
step and gets ``terminal_reward``. A termination without a kappa-violation at its step drops
nothing and is penalised itself. If the whole episode is one violating run, nothing is left to
penalise.
"""

from __future__ import annotations

import numpy as np


def discard_after_violation(
    terminated: np.ndarray, violating: np.ndarray, truncated: np.ndarray, max_discard: int
) -> tuple[np.ndarray, np.ndarray]:
    """(keep (T, N) bool, new terminal step (T, N) bool) for (T, N) step flags."""
    steps, n = terminated.shape
    keep = np.ones((steps, n), dtype=bool)
    terminal = np.zeros((steps, n), dtype=bool)
    ended = terminated | truncated
    for t_end, env in zip(*np.nonzero(terminated), strict=True):
        start = t_end
        while start > 0 and not ended[start - 1, env]:  # first step of this episode
            start -= 1
        k = t_end
        while k >= start and violating[k, env] and t_end - k < max_discard:
            k -= 1
        keep[k + 1 : t_end + 1, env] = False
        if k >= start:
            terminal[k, env] = True
    return keep, terminal
