"""The authors' Dropout baseline: their encoder-decoder, trained with dropout, judging itself.

:class:`AuthorsDropout` is :class:`~assist.authors.assistant.AuthorsAssistant`
with dropout after every hidden tanh of the encoder and the decoder (their
``train_cae_dropout.py``: 0.1), whose confidence is read from the spread of
``samples`` Monte-Carlo passes at the current state (fresh dropout masks, the
deterministic latent), not from the discriminator. The paper describes that
signal ("if the model outputs have high variance, the robot is unsure"); the
code that turned the spread into their plotted confidence is not in their
repository, so the spread is mapped the way sari's Dropout maps it
(:class:`assist.dropout.DropoutDAgger`): ``C`` is the share of the training
states whose spread was at least as large. The action is the deterministic one
(dropout off) times ``gain``; beta is ``C`` after the human-only start.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from assist.authors.assistant import AuthorsAssistant
from assist.authors.config import AuthorsConfig
from assist.authors.samples import encoder_input, logged
from assist.base import FitReport
from assist.data import Interaction
from assist.errors import AssistError
from assist.networks import NumpyMLP

DROPOUT = 0.1
"""Their dropout probability (used when the given config has none)."""
SAMPLES = 20
"""Monte-Carlo passes per step (sari's Dropout's count; theirs is not in the repository)."""
LEVELS = np.linspace(0.0, 1.0, 101)
"""Levels of the training-spread quantiles kept for the confidence."""


def sampled(net: NumpyMLP, x: np.ndarray, rate: float, rng: np.random.Generator) -> np.ndarray:
    """``net`` on rows ``x`` (S, N, F) with dropout after each hidden tanh (inverted scaling)."""
    h = x
    last = len(net.weights) - 1
    keep = 1.0 - rate
    for i, (w, b) in enumerate(zip(net.weights, net.biases, strict=True)):
        h = h @ w + b
        if i < last:
            h = np.tanh(h) * (rng.random(h.shape) < keep) / keep
    return h


class AuthorsDropout(AuthorsAssistant):
    """The authors' dropout encoder-decoder; beta from the spread of its sampled actions.

    Args:
        config: The recipe's choices (``dropout`` 0 becomes :data:`DROPOUT`;
            ``policy`` must be ``latent``). The discriminator is trained but unused.
        samples: Monte-Carlo passes per step.
    """

    name = "authors_dropout"

    def __init__(self, config: AuthorsConfig | None = None, samples: int = SAMPLES) -> None:
        cfg = config or AuthorsConfig()
        if cfg.dropout <= 0:
            cfg = replace(cfg, dropout=DROPOUT)
        if cfg.policy != "latent" or samples < 2:
            raise AssistError(
                f"AuthorsDropout: needs policy 'latent' and samples >= 2, "
                f"got {cfg.policy!r} and {samples}"
            )
        self.samples = int(samples)
        self.spread_quantiles: np.ndarray | None = None
        super().__init__(cfg)

    def reset(self) -> None:
        """A new trial (the sample stream restarts too: trials are reproducible)."""
        super().reset()
        self._rng = np.random.default_rng(self.config.seed)

    def spread(self, start: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Mean over joints of the std over samples of the action, per state of ``q`` (N, 7)."""
        if self._fast is None:
            raise AssistError("authors' dropout: not trained")
        enc, dec, _ = self._fast
        if enc is None:  # pragma: no cover - the constructor requires a latent policy
            raise AssistError("authors' dropout: no encoder")
        q = np.atleast_2d(q)
        rows = encoder_input(start, q, self.config.encoder_input)
        x = np.broadcast_to(rows, (self.samples, *rows.shape))
        z = sampled(enc, x, self.config.dropout, self._rng)
        states = np.broadcast_to(q, (self.samples, *q.shape))
        acts = sampled(dec, np.concatenate([z, states], axis=2), self.config.dropout, self._rng)
        return np.asarray(acts.std(axis=0).mean(axis=-1))

    def fit(self, interactions: Sequence[Interaction]) -> FitReport:
        """Fit as the authors' recipe does, then calibrate the spread on the logged states."""
        report = super().fit(interactions)
        self._rng = np.random.default_rng(self.config.seed + len(interactions))
        spreads = []
        for inter in interactions:
            q = logged(inter, self.config.log_period)
            spreads.append(self.spread(q[0], q))
        self.spread_quantiles = np.quantile(np.concatenate(spreads), LEVELS)
        self.reset()
        return report

    def confidence_of(self, spread: float) -> float:
        """Share of training states whose spread was at least ``spread``, in [0, 1]."""
        if self.spread_quantiles is None:
            return 0.0
        return float(1.0 - np.interp(spread, self.spread_quantiles, LEVELS))

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """``(gain * D(z, q), C)`` with C from the spread, beta 0 during the human-only start."""
        q = np.asarray(q, dtype=float)
        if self.start is None:
            self.start = q.copy()
        a_r, _ = self.proposal(q)
        self.confidence = self.confidence_of(float(self.spread(self.start, q)[0]))
        beta = self.confidence if self.steps >= self.delay_steps() else 0.0
        self.steps += 1
        return a_r, beta
