"""DropoutDAgger (Menda et al. 2017) as the paper uses it: the learned model judges itself.

:class:`DropoutDAgger` is the learned assistant's own encoder-decoder
(:class:`assist.sari.SariAssistant`, the same recipe and data), trained with
dropout on the decoder and without a discriminator. At each step with human
input it samples the encoder-decoder ``samples`` times at the current state
(a latent drawn from the encoder's Gaussian, a fresh dropout mask in the
decoder) and reads its confidence from the spread of the sampled actions:
``C`` is the share of the training steps on which the spread was at least as
large (1: as sure as it ever was, 0: less sure than anywhere in training).
``beta`` follows ``C`` through the same :class:`assist.arbitration.Arbiter`
as the learned assistant, so the two differ only in the confidence signal.
The action itself is the deterministic one (dropout off, the latent's mean).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from assist.errors import AssistError
from assist.networks import NumpyMLP
from assist.sari.assistant import SariAssistant
from assist.sari.config import SariConfig
from assist.steps import Pair, stack

DEFAULT_DROPOUT = 0.274
"""Dropout probability used when the given config has none.

It and the default ``samples`` are what ``sari tune dropout`` chose (8 configurations
on tuning seeds 0-2, the AUC of the confidence, seen deviated glass trials against
unseen behaviour; log: ``study/experiments/tuned/tune_dropout.json``).
"""

DEFAULT_SAMPLES = 20
"""Action samples per step."""

LEVELS = np.linspace(0.0, 1.0, 101)
"""Levels of the training-spread quantiles kept for the confidence."""


def sample_actions(
    encoder: NumpyMLP,
    decoder: NumpyMLP,
    latent: int,
    rate: float,
    features: np.ndarray,
    q: np.ndarray,
    samples: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """Monte-Carlo samples of the normalized action, shape (samples, N, 7).

    Args:
        encoder: The encoder's numpy twin (mean, then log-variance of the latent).
        decoder: The decoder's numpy twin (its dropout is applied here).
        latent: Latent dimension.
        rate: Dropout probability of the decoder's hidden layers.
        features: History features (N, F).
        q: Normalized joint positions (N, 7).
        samples: Number of samples.
        rng: Draws the latents and the dropout masks.
    """
    out = encoder(features)
    mean, log_var = out[:, :latent], np.clip(out[:, latent:], -6.0, 2.0)
    std = np.exp(0.5 * log_var)
    n = len(features)
    z = mean[None] + std[None] * rng.standard_normal((samples, n, latent))
    h = np.concatenate([np.broadcast_to(q, (samples, n, q.shape[1])), z], axis=2)
    last = len(decoder.weights) - 1
    keep = 1.0 - rate
    for i, (w, b) in enumerate(zip(decoder.weights, decoder.biases, strict=True)):
        h = h @ w + b
        if i < last:
            h = np.tanh(h * (rng.random(h.shape) < keep) / keep)
    return h


class DropoutDAgger(SariAssistant):
    """The learned encoder-decoder whose beta follows the spread of its MC-dropout samples.

    Args:
        config: The learned assistant's settings (``dropout`` > 0; when 0,
            :data:`DEFAULT_DROPOUT`). The discriminator's settings are unused.
        samples: Action samples per step.
    """

    name = "dropout"

    def __init__(self, config: SariConfig | None = None, samples: int = DEFAULT_SAMPLES) -> None:
        cfg = config or SariConfig()
        if cfg.dropout <= 0:
            cfg = replace(cfg, dropout=DEFAULT_DROPOUT)
        if not 0 < cfg.dropout < 1 or samples < 2:
            raise AssistError(
                f"DropoutDAgger: need 0 < dropout < 1 and samples >= 2, "
                f"got {cfg.dropout} and {samples}"
            )
        self.samples = int(samples)
        self._rng = np.random.default_rng(cfg.seed)
        self.spread_quantiles: np.ndarray | None = None
        self.spread = float("nan")
        super().__init__(cfg)

    def reset(self) -> None:
        """A new interaction (the sample stream restarts too: trials are reproducible)."""
        super().reset()
        self._rng = np.random.default_rng(self.config.seed)

    def _spread(self, features: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Mean over joints of the std over samples of the normalized action, per row."""
        if self._fast is None:
            raise AssistError("dropout: not trained")
        enc, dec, _ = self._fast
        acts = sample_actions(
            enc, dec, self.config.latent, self.config.dropout, features, q, self.samples, self._rng
        )
        return acts.std(axis=0).mean(axis=-1)

    def confidence_of(self, spread: float) -> float:
        """Share of training steps whose spread was at least ``spread``, in [0, 1]."""
        if self.spread_quantiles is None:
            return 0.0
        return float(1.0 - np.interp(spread, self.spread_quantiles, LEVELS))

    def _fit_return(
        self,
        pairs: list[Pair],
        rng: np.random.Generator,
        dt: float,
        warm: bool,
        gen: torch.Generator,
        progress: bool,
    ) -> dict[str, float]:
        """No discriminator: calibrate the confidence on the spread over the training steps."""
        norm = self.norm
        if norm is None:  # pragma: no cover - fit sets it first
            raise AssistError("fit: no normalizer")
        self.encoder.eval()
        self.decoder.eval()
        enc = NumpyMLP(self.encoder.mlp)
        self._fast = (enc, NumpyMLP(self.decoder), enc)  # no discriminator
        data = stack(norm, pairs)
        rows = data.active
        self._rng = np.random.default_rng(self.config.seed + len(pairs))
        spread = self._spread(data.features[rows], data.q[rows])
        self.spread_quantiles = np.quantile(spread, LEVELS)
        return {"spread_median": float(np.median(spread))}

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The deterministic action; beta from the spread of the sampled ones."""
        if self._fast is None or self.norm is None or self._history is None:
            return np.zeros(7), 0.0
        enc, dec, _ = self._fast
        norm, hist = self.norm, self._history
        h = hist.features
        qn = norm.q(q)
        z = enc(h)[: self.config.latent]
        predicted = dec(np.concatenate([qn, z]))
        active = bool(np.any(a_h != 0.0))
        cosine: float | None = None
        if active:
            self.spread = float(self._spread(h[None], qn[None])[0])
            self.confidence = self.confidence_of(self.spread)
            an = norm.a(a_h)
            size = float(np.linalg.norm(an) * np.linalg.norm(predicted))
            cosine = float(an @ predicted) / size if size > 1e-12 else None
        hist.update(q, a_h)
        return predicted * norm.a_scale, self.arbiter.step(self.confidence, active, cosine)

    def metadata(self) -> dict[str, Any]:
        """The learned assistant's metadata, the sample count and the spread quantiles."""
        meta = super().metadata()
        meta["samples"] = self.samples
        sq = self.spread_quantiles
        meta["spread_quantiles"] = None if sq is None else sq.tolist()
        return meta

    @classmethod
    def load(cls, path: str | Path) -> DropoutDAgger:
        """Read a checkpoint written by :meth:`save` (see :meth:`SariAssistant.load`)."""
        loaded = super().load(path)
        meta = json.loads(Path(path).with_suffix(".json").read_text())
        if not isinstance(loaded, DropoutDAgger):  # pragma: no cover - cls is DropoutDAgger
            raise AssistError(f"{path}: not a dropout checkpoint")
        loaded.samples = int(meta.get("samples", DEFAULT_SAMPLES))
        sq = meta.get("spread_quantiles")
        loaded.spread_quantiles = None if sq is None else np.asarray(sq, dtype=float)
        loaded.reset()
        return loaded
