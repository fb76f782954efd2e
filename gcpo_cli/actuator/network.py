"""The actuator network of Hwangbo et al. (2019) and the environment's batched runner for it.

An MLP with softsign activations maps the joint position error (target - measured) and the joint
velocity, each at the current control step and two earlier samples ``spacing`` steps apart, to
the joint torque; one network serves all 12 joints, whichever joints its data came from (the
sidecar and ``meta["joints"]`` name them). The input and output normalisation are
buffers of the module, so they travel with the weights, into the TorchScript copy too.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numba
import numpy as np
import torch
from torch import nn

from gcpo_cli.actuator.checks import check
from gcpo_cli.errors import GcpoError
from gcpo_cli.runs import atomic_write

FORMAT = "gcpo-actuator-net/1"
HISTORY = 3  # samples of each input: now, now - spacing, now - 2 spacing


def input_names(spacing: int) -> list[str]:
    lags = [k * spacing for k in range(HISTORY)]
    return [f"position_error_t-{lag}" for lag in lags] + [f"velocity_t-{lag}" for lag in lags]


class ActuatorNet(nn.Module):
    """(B, 6) inputs -> (B, 1) torque, normalisation included."""

    def __init__(self, hidden: list[int]) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = 2 * HISTORY
        for h in hidden:
            layers += [nn.Linear(width, h), nn.Softsign()]
            width = h
        layers.append(nn.Linear(width, 1))
        self.mlp = nn.Sequential(*layers)
        self.register_buffer("in_mean", torch.zeros(2 * HISTORY))
        self.register_buffer("in_std", torch.ones(2 * HISTORY))
        self.register_buffer("out_mean", torch.zeros(1))
        self.register_buffer("out_std", torch.ones(1))

    def set_normaliser(self, x: np.ndarray, y: np.ndarray) -> None:
        """Per-input mean and spread of the training data (the spread floored, so that a
        constant input does not blow up)."""
        self.in_mean.copy_(torch.as_tensor(x.mean(0)))
        self.in_std.copy_(torch.as_tensor(np.maximum(x.std(0), 1e-3)))
        self.out_mean.copy_(torch.as_tensor(y.mean(keepdims=True)))
        self.out_std.copy_(torch.as_tensor(np.maximum(y.std(keepdims=True), 1e-3)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.mlp((x - self.in_mean) / self.in_std) * self.out_std + self.out_mean


def save(net: ActuatorNet, path: Path, spacing: int, meta: dict) -> Path:
    """``path`` (state dict + architecture, for ``torch.load(weights_only=True)``) and a
    TorchScript copy beside it; both written atomically. Returns the TorchScript path."""
    hidden = [m.out_features for m in net.mlp if isinstance(m, nn.Linear)][:-1]
    payload = {
        "format": FORMAT,
        "hidden": hidden,
        "spacing": spacing,
        "inputs": input_names(spacing),
        "state_dict": {k: v.detach().clone() for k, v in net.state_dict().items()},
        "meta": meta,
    }
    atomic_write(path, lambda p: torch.save(payload, p))
    with warnings.catch_warnings():  # deprecated in torch 2.9+, but the format users load in C++
        warnings.simplefilter("ignore", DeprecationWarning)
        scripted = torch.jit.script(net.eval())
    ts_path = path.with_suffix(".torchscript.pt")
    atomic_write(ts_path, lambda p: scripted.save(str(p)))
    return ts_path


def load(path: str | Path) -> tuple[ActuatorNet, int, dict]:
    """The network, its history spacing and its metadata; a clear error for a missing file."""
    path = Path(path)
    check({"type": "net", "path": str(path)})
    payload = torch.load(path, weights_only=True, map_location="cpu")
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise GcpoError(f"actuator.path: '{path}' is not a gcpo actuator network ({FORMAT})")
    net = ActuatorNet(list(payload["hidden"]))
    net.load_state_dict(payload["state_dict"])
    return net.eval(), int(payload["spacing"]), dict(payload["meta"])


_ONE = np.float32(1.0)


@numba.njit(cache=True)
def _layer(w: np.ndarray, b: np.ndarray, h: np.ndarray, softsign: bool) -> np.ndarray:
    """w @ h + b for features x rows ``h``, float32, softsign applied if asked; each output is
    summed over the inputs in their order whatever the number of rows. A BLAS product picks its
    kernel by the matrix sizes: at 32 inputs OpenBLAS's sums for 12 or 24 rows differ in the
    last bits from the same rows' inside a larger batch (measured), so the torques, and then a
    whole run, changed with the number of instances per process."""
    n_out, n_in = w.shape
    rows = h.shape[1]
    out = np.empty((n_out, rows), np.float32)
    acc = np.empty(rows, np.float32)
    for j in range(n_out):
        acc[:] = 0.0
        for k in range(n_in):
            wjk = w[j, k]
            for r in range(rows):
                acc[r] += wjk * h[k, r]
        for r in range(rows):
            v = acc[r] + b[j, 0]
            out[j, r] = v / (_ONE + abs(v)) if softsign else v
    return out


class NetActuator:
    """The network as the environment's actuator: one batched evaluation per control step for
    all environments and joints, its input history kept in preallocated ring buffers.

    The forward pass runs compiled (:func:`_layer`) on the network's own weights (float32): at
    a few hundred rows per call, torch's per-operation overhead costs more than the arithmetic
    (measured ~120 us per call in torch against ~65 us in NumPy), and a row's torque must not
    depend on how many rows share the call: an instance gives the same torques in one process
    or spread over workers. ``tests/test_actuator.py`` checks it against the torch module.
    """

    hold = True  # one torque per control step, held over the substeps

    def __init__(
        self, path: str | Path, num_envs: int, error_scale: np.ndarray | None = None
    ) -> None:
        net, self.spacing, self.meta = load(path)
        # per-joint factor on the position error (a weakened drive): (12,) for every instance or
        # (num_envs, 12), flattened as the rows of the history are
        self._error_scale = (
            None
            if error_scale is None
            else np.broadcast_to(np.asarray(error_scale, np.float32), (num_envs, 12)).reshape(-1)
        )
        linear = [m for m in net.mlp if isinstance(m, nn.Linear)]
        self._layers = [
            (m.weight.detach().numpy().astype(np.float32), m.bias.detach().numpy()[:, None])
            for m in linear
        ]
        self._in_mean = net.in_mean.numpy()[:, None].astype(np.float32)
        self._in_scale = (1.0 / net.in_std.numpy()[:, None]).astype(np.float32)
        self._out = (float(net.out_std), float(net.out_mean))
        depth = (HISTORY - 1) * self.spacing + 1
        self._error = np.zeros((depth, num_envs * 12), dtype=np.float32)
        self._velocity = np.zeros((depth, num_envs * 12), dtype=np.float32)
        self._x = np.zeros((2 * HISTORY, num_envs * 12), dtype=np.float32)  # features x rows
        self._now = 0
        self._lags = np.arange(HISTORY) * self.spacing

    def reset(self, env_ids: np.ndarray, q: np.ndarray) -> None:
        """A robot at rest on its targets: no error, no velocity in the history."""
        cols = (np.asarray(env_ids)[:, None] * 12 + np.arange(12)).reshape(-1)
        self._error[:, cols] = 0.0
        self._velocity[:, cols] = 0.0

    def __call__(self, target, q, qd, dt) -> np.ndarray:
        depth = len(self._error)
        self._now = (self._now + 1) % depth
        self._error[self._now] = (target - q).reshape(-1)
        if self._error_scale is not None:
            self._error[self._now] *= self._error_scale
        self._velocity[self._now] = qd.reshape(-1)
        rows = (self._now - self._lags) % depth
        np.take(self._error, rows, axis=0, out=self._x[:HISTORY])
        np.take(self._velocity, rows, axis=0, out=self._x[HISTORY:])
        h = (self._x - self._in_mean) * self._in_scale
        for k, (w, b) in enumerate(self._layers):
            h = _layer(w, b, h, k < len(self._layers) - 1)
        out = h * self._out[0] + self._out[1]
        return out.reshape(-1, 12).astype(float)
