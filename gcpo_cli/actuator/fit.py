"""Supervised fit of the actuator network (Hwangbo et al. 2019) to drive data.

Rows are (joint, control step) pairs with their input history; the split into training and
validation is by time block, not by row, so that neighbouring, nearly identical samples never
sit on both sides (nor the same instants of two joints of one robot). Adam on the mean squared
torque error; training stops when the validation error has not improved for ``patience`` epochs
and the best weights are kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from rich.progress import Progress

from gcpo_cli.actuator.logs import DriveSeries
from gcpo_cli.actuator.network import HISTORY, ActuatorNet
from gcpo_cli.errors import GcpoError


@dataclass
class Samples:
    x: np.ndarray  # (R, 6) network inputs
    y: np.ndarray  # (R,) measured torque
    block: np.ndarray  # (R,) time block each row belongs to (for the split)
    step: np.ndarray  # (R,) control step within its series
    time: np.ndarray  # (R,) s from the start of its segment
    source: np.ndarray  # (R,) segment (of one log) the row comes from
    joint: np.ndarray  # (R,) joint index
    desired_position: np.ndarray  # (R,) for the ideal-PD baseline
    position: np.ndarray
    velocity: np.ndarray


def samples(series: list[DriveSeries], spacing: int, block_s: float) -> Samples:
    """Every step with a full input history inside its own time block.

    Blocks are ``block_s`` windows of time from the start of each segment, shared by all joints
    of the segment; as a row's history never reaches into another block, no measured sample
    feeds both a training and a validation row (the gap at each edge is the history window)."""
    span = (HISTORY - 1) * spacing
    lags = np.arange(HISTORY) * spacing
    local = [np.floor(s.time / block_s + 1e-9).astype(int) for s in series]
    width: dict[int, int] = {}
    for s, b in zip(series, local, strict=True):
        width[s.source] = max(width.get(s.source, 0), int(b[-1]) + 1 if len(b) else 0)
    offset, total = {}, 0
    for source in sorted(width):
        offset[source], total = total, total + width[source]
    parts: list[dict[str, np.ndarray]] = []
    for s, b in zip(series, local, strict=True):
        k = np.arange(span, len(s))
        keep = k[b[k] == b[k - span]]  # history inside the row's own block
        if len(keep) == 0:
            continue
        hist = keep[:, None] - lags[None, :]  # (K, 3)
        error = s.desired_position - s.position
        parts.append(
            {
                "x": np.concatenate([error[hist], s.velocity[hist]], axis=1),
                "y": s.torque[keep],
                "block": offset[s.source] + b[keep],
                "step": keep,
                "time": s.time[keep],
                "source": np.full(len(keep), s.source),
                "joint": np.full(len(keep), s.joint),
                "desired_position": s.desired_position[keep],
                "position": s.position[keep],
                "velocity": s.velocity[keep],
            }
        )
    if not parts:
        raise GcpoError(
            f"fit_actuator.logs: no sample has a full input history ({span + 1} control steps "
            "inside one time block); the data is too short"
        )
    return Samples(**{k: np.concatenate([p[k] for p in parts]) for k in parts[0]})


def blocked_samples(
    series: list[DriveSeries], spacing: int, block_s: float, min_blocks: int, dt: float
) -> tuple[Samples, float]:
    """The rows and the block length used: ``block_s``, halved while the data holds fewer than
    ``min_blocks`` blocks (a short log) and a block still spans 8 input histories."""
    shortest = 8 * (HISTORY - 1) * spacing * dt
    while True:
        rows = samples(series, spacing, block_s)
        if len(np.unique(rows.block)) >= min_blocks or block_s / 2 < shortest:
            break
        block_s /= 2
    n = len(np.unique(rows.block))
    if n < 2:
        raise GcpoError(
            f"fit_actuator.logs: the data holds {n} time block of {block_s:.3g} s with a full "
            "input history; holding out validation needs at least 2 (a longer log, or several)"
        )
    return rows, block_s


def split_blocks(blocks: np.ndarray, val_fraction: float, seed: int) -> np.ndarray:
    """A boolean validation mask over rows: a random ``val_fraction`` of the time blocks, at
    least one and never all of them."""
    unique = np.unique(blocks)
    rng = np.random.default_rng(seed)
    n_val = min(len(unique) - 1, max(1, int(round(val_fraction * len(unique)))))
    val = rng.choice(unique, size=n_val, replace=False)
    return np.isin(blocks, val)


@dataclass(frozen=True)
class TrainParams:
    """``fit_actuator.train``, every key required (conf/fit_actuator.yaml holds the values)."""

    epochs: int
    batch_size: int
    min_batches: int
    lr: float
    patience: int

    def batch_for(self, n_samples: int) -> int:
        """The minibatch size for ``n_samples`` training rows: ``batch_size``, made smaller for
        a short log so that an epoch still takes ``min_batches`` Adam steps (with one batch an
        epoch, a 5.7 s log of one joint stopped after 47 steps, worse than the ideal PD on its
        own training data)."""
        return max(1, min(self.batch_size, -(-n_samples // self.min_batches)))


@dataclass
class FitResult:
    net: ActuatorNet
    train_rmse: list[float]
    val_rmse: list[float]
    best_epoch: int


def rmse(pred: np.ndarray, target: np.ndarray) -> float:
    return float(np.sqrt(np.mean((pred - target) ** 2)))


def predict(net: ActuatorNet, x: np.ndarray, batch: int = 65536) -> np.ndarray:
    with torch.inference_mode():
        out = [
            net(torch.as_tensor(x[i : i + batch], dtype=torch.float32))
            for i in range(0, len(x), batch)
        ]
    return torch.cat(out).numpy()[:, 0].astype(float)


def fit(
    hidden: list[int],
    x_train: np.ndarray,
    y_train: np.ndarray,
    x_val: np.ndarray,
    y_val: np.ndarray,
    params: TrainParams,
    seed: int,
    progress: bool = False,
) -> FitResult:
    torch.manual_seed(seed)
    net = ActuatorNet(hidden)
    net.set_normaliser(x_train, y_train)
    opt = torch.optim.Adam(net.parameters(), lr=params.lr)
    xt = torch.as_tensor(x_train, dtype=torch.float32)
    yt = torch.as_tensor(y_train, dtype=torch.float32)[:, None]
    gen = torch.Generator().manual_seed(seed)
    best, best_epoch, best_state = np.inf, -1, None
    train_curve, val_curve = [], []
    batch = params.batch_for(len(xt))
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task("fit-actuator", total=params.epochs)
        for epoch in range(params.epochs):
            net.train()
            order = torch.randperm(len(xt), generator=gen)
            total = 0.0
            for i in range(0, len(xt), batch):
                idx = order[i : i + batch]
                loss = torch.mean(((net(xt[idx]) - yt[idx]) / net.out_std) ** 2)
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += loss.item() * len(idx)
            net.eval()
            train_curve.append(float(np.sqrt(total / len(xt)) * float(net.out_std)))
            val_curve.append(rmse(predict(net, x_val), y_val))
            bar.advance(task)
            if val_curve[-1] < best:
                best, best_epoch = val_curve[-1], epoch
                best_state = {k: v.clone() for k, v in net.state_dict().items()}
            elif epoch - best_epoch >= params.patience:
                break
    net.load_state_dict(best_state)
    return FitResult(net.eval(), train_curve, val_curve, best_epoch)
