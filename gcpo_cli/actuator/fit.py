"""Supervised fit of the actuator network (Hwangbo et al. 2019) to drive data.

Rows are (joint, control step) pairs with their input history; the split into training and
validation is by time block, not by row, so that neighbouring, nearly identical samples never
sit on both sides. Adam on the mean squared torque error; training stops when the validation
error has not improved for ``patience`` epochs and the best weights are kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from rich.progress import Progress

from gcpo_cli.actuator.logs import DriveSegment
from gcpo_cli.actuator.network import HISTORY, ActuatorNet


@dataclass
class Samples:
    x: np.ndarray  # (R, 6) network inputs
    y: np.ndarray  # (R,) measured torque
    block: np.ndarray  # (R,) time block each row belongs to (for the split)
    step: np.ndarray  # (R,) control step within its segment
    joint: np.ndarray  # (R,) joint index
    desired_position: np.ndarray  # (R,) for the ideal-PD baseline
    position: np.ndarray
    velocity: np.ndarray


def samples(segments: list[DriveSegment], spacing: int, block_steps: int) -> Samples:
    """Every (step, joint) with a full input history inside its own time block."""
    lags = np.arange(HISTORY) * spacing
    parts: list[dict[str, np.ndarray]] = []
    first_block = 0
    for seg in segments:
        error = seg.desired_position - seg.position
        t = np.arange(len(seg))
        block = first_block + t // block_steps
        keep = t[(t % block_steps) >= lags[-1]]  # history never reaches into another block
        if len(keep) == 0:
            first_block = int(block[-1]) + 1
            continue
        hist = keep[:, None] - lags[None, :]  # (K, 3)
        x = np.concatenate([error[hist], seg.velocity[hist]], axis=1)  # (K, 6, 12)
        parts.append(
            {
                "x": x.transpose(0, 2, 1).reshape(-1, 2 * HISTORY),
                "y": seg.torque[keep].reshape(-1),
                "block": np.repeat(block[keep], 12),
                "step": np.repeat(keep, 12),
                "joint": np.tile(np.arange(12), len(keep)),
                "desired_position": seg.desired_position[keep].reshape(-1),
                "position": seg.position[keep].reshape(-1),
                "velocity": seg.velocity[keep].reshape(-1),
            }
        )
        first_block = int(block[-1]) + 1
    if not parts:
        raise ValueError("no sample has a full input history; the log is too short")
    return Samples(**{k: np.concatenate([p[k] for p in parts]) for k in parts[0]})


def split_blocks(blocks: np.ndarray, val_fraction: float, seed: int) -> np.ndarray:
    """A boolean validation mask over rows: a random ``val_fraction`` of the time blocks."""
    unique = np.unique(blocks)
    rng = np.random.default_rng(seed)
    n_val = max(1, int(round(val_fraction * len(unique))))
    if n_val >= len(unique):
        raise ValueError(f"{len(unique)} time blocks cannot be split {val_fraction:.0%} validation")
    val = rng.choice(unique, size=n_val, replace=False)
    return np.isin(blocks, val)


@dataclass(frozen=True)
class TrainParams:
    """``fit_actuator.train``, every key required (conf/fit_actuator.yaml holds the values)."""

    epochs: int
    batch_size: int
    lr: float
    patience: int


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
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task("fit-actuator", total=params.epochs)
        for epoch in range(params.epochs):
            net.train()
            order = torch.randperm(len(xt), generator=gen)
            total = 0.0
            for i in range(0, len(xt), params.batch_size):
                idx = order[i : i + params.batch_size]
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
