"""Small networks of the learned assistants, and their numpy twins for the control loop.

Training uses torch. At run time one control step needs three tiny
multilayer perceptrons; torch's per-call overhead would cost more than the
arithmetic, so :class:`NumpyMLP` copies the trained weights and evaluates the
same function with numpy (equal to float precision; tested).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from assist.errors import AssistError


class MLP(nn.Module):
    """A tanh multilayer perceptron with an optional dropout before each hidden activation.

    Args:
        sizes: Layer widths, input first, output last.
        dropout: Dropout probability on hidden layers (0 disables it).
    """

    def __init__(self, sizes: Sequence[int], dropout: float = 0.0) -> None:
        super().__init__()
        if len(sizes) < 2 or any(s < 1 for s in sizes):
            raise AssistError(f"MLP: need at least two positive layer sizes, got {list(sizes)}")
        layers: list[nn.Module] = []
        for i, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
            layers.append(nn.Linear(n_in, n_out))
            if i < len(sizes) - 2:
                if dropout > 0:
                    layers.append(nn.Dropout(dropout))
                layers.append(nn.Tanh())
        self.net = nn.Sequential(*layers)
        self.sizes = tuple(sizes)
        self.dropout = dropout

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Evaluate the network."""
        out: torch.Tensor = self.net(x)
        return out


class NumpyMLP:
    """The deterministic (dropout-free) function of a trained :class:`MLP`, in numpy."""

    def __init__(self, mlp: MLP) -> None:
        linears = [m for m in mlp.net if isinstance(m, nn.Linear)]
        self.weights = [
            lin.weight.detach().cpu().numpy().astype(np.float64).T.copy() for lin in linears
        ]
        self.biases = [lin.bias.detach().cpu().numpy().astype(np.float64).copy() for lin in linears]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Evaluate on one input vector or a batch of rows."""
        h = x
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = h @ w  # a new array: the in-place steps below touch nothing of the caller's
            h += b
            if i < last:
                np.tanh(h, out=h)
        return h


class Encoder(nn.Module):
    """History summary to a diagonal Gaussian over the latent task space (paper Eq. 3)."""

    def __init__(self, n_features: int, latent: int, hidden: int) -> None:
        super().__init__()
        self.latent = latent
        self.mlp = MLP([n_features, hidden, hidden, 2 * latent])

    def forward(self, h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and log-variance (clamped to [-6, 2]) of the latent."""
        out = self.mlp(h)
        mean, log_var = out[..., : self.latent], out[..., self.latent :]
        return mean, log_var.clamp(-6.0, 2.0)


def save_checkpoint(path: str | Path, state: dict[str, Any], metadata: dict[str, Any]) -> Path:
    """Write ``state`` (tensors) to ``path`` and ``metadata`` beside it as ``.json``.

    The weights go to a temporary file first and are renamed into place, so a
    crash never leaves a half-written checkpoint under the final name.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    torch.save(state, tmp)
    tmp.replace(out)
    out.with_suffix(".json").write_text(json.dumps(metadata, indent=2) + "\n")
    return out


def set_seed_locally(seed: int) -> torch.Generator:
    """A torch generator for data order; weights are initialized from the same seed.

    Call inside ``torch.random.fork_rng()`` so that seeding touches no global state
    outside the block.
    """
    torch.manual_seed(seed)
    return torch.Generator().manual_seed(seed + 1)


def auc(scores_pos: np.ndarray, scores_neg: np.ndarray) -> float:
    """Area under the ROC curve: the chance a positive outscores a negative (ties count half)."""
    pos, neg = np.asarray(scores_pos, float).ravel(), np.asarray(scores_neg, float).ravel()
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    scores = np.concatenate([pos, neg])
    order = scores.argsort(kind="mergesort")
    ranks = np.empty(len(scores))
    sorted_scores = scores[order]
    # average ranks over ties
    i = 0
    while i < len(scores):
        j = i
        while j + 1 < len(scores) and sorted_scores[j + 1] == sorted_scores[i]:
            j += 1
        ranks[order[i : j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    rank_sum = ranks[: len(pos)].sum()
    return float((rank_sum - len(pos) * (len(pos) + 1) / 2.0) / (len(pos) * len(neg)))
