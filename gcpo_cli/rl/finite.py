"""Stop training at the first NaN/Inf, naming what held it, before it reaches the weights.

A rollout is checked before any update uses it (observations, rewards, costs), and every
minibatch's gradients before the optimiser applies them, so the state saved as the last good
checkpoint is never one that has learnt from broken numbers.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch


class NonFinite(Exception):
    """A quantity of the current iteration holds NaN or Inf; the message names it."""


def require_finite(quantity: str, values: np.ndarray, names: Sequence[str] = ()) -> None:
    """Raise :class:`NonFinite` if ``values`` has a NaN/Inf; ``names`` label its last axis."""
    bad = ~np.isfinite(values)
    if not bad.any():
        return
    where = ""
    if names and values.ndim >= 1 and values.shape[-1] == len(names):
        columns = np.flatnonzero(bad.reshape(-1, len(names)).any(axis=0))
        where = (
            f" ({', '.join(names[c] for c in columns[:4])}{', ...' if len(columns) > 4 else ''})"
        )
    raise NonFinite(f"{quantity}{where} holds {int(bad.sum())} NaN/Inf value(s)")


def require_finite_gradients(module: torch.nn.Module) -> None:
    for name, p in module.named_parameters():
        if p.grad is not None and not torch.isfinite(p.grad).all():
            raise NonFinite(f"the gradient of {name} holds NaN/Inf")


def clip_finite_gradients(module: torch.nn.Module, max_norm: float) -> None:
    """The gradients scaled to a total norm of at most ``max_norm`` (``clip_grad_norm_``, in its
    two halves), after :func:`require_finite_gradients`. That check runs only where the total
    norm is not finite, which it is whenever a gradient holds a NaN/Inf: one reduction instead
    of one per parameter (1 ms of a ~30 ms PPO minibatch step, profiled)."""
    params = list(module.parameters())
    total = torch.nn.utils.get_total_norm([p.grad for p in params if p.grad is not None])
    if not torch.isfinite(total):
        require_finite_gradients(module)  # names the parameter; an overflow alone goes on
    torch.nn.utils.clip_grads_with_norm_(params, max_norm, total)
