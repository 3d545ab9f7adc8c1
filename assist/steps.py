"""Training steps stacked from recorded interactions: what every learner is fit on.

:func:`stack` turns interactions into one table of steps (history features,
normalized state and human action, whether the human was active, where each
interaction starts). The learned assistant, DAgger and Dropout all train on
this table (:mod:`assist.recipe`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from assist.history import FEATURES, Normalizer, batch_features

Pair = tuple[np.ndarray, np.ndarray]
"""One interaction's joint positions q (T, 7) [rad] and human actions a_H (T, 7) [rad/s]."""


@dataclass
class Steps:
    """Stacked training steps of several interactions.

    Attributes:
        features: (N, F) history features before each step.
        q: (N, 7) normalized joint positions.
        a: (N, 7) normalized human actions.
        active: (N,) whether the step is used (the human was active).
        start: (N,) index of the first row of the step's interaction.
    """

    features: np.ndarray
    q: np.ndarray
    a: np.ndarray
    active: np.ndarray
    start: np.ndarray


def stack(norm: Normalizer, pairs: Sequence[Pair], onsets: Sequence[int] | None = None) -> Steps:
    """Stack interactions; with ``onsets``, steps before each onset count as inactive.

    The normalized states and actions are computed on all rows at once and the
    history summaries written into the table in place (the values of stacking
    each interaction's own, bit for bit; tested).
    """
    lengths = np.array([len(q) for q, _ in pairs], dtype=np.int64)
    q_all = np.concatenate([q for q, _ in pairs])
    a_all = np.concatenate([a_h for _, a_h in pairs])
    starts = np.cumsum(lengths) - lengths
    feats = np.empty((len(q_all), FEATURES))
    for (q, a_h), first, length in zip(pairs, starts, lengths, strict=True):
        batch_features(norm, q, a_h, out=feats[first : first + length])
    active = np.any(a_all != 0.0, axis=1)
    if onsets is not None:
        for i, (first, length) in enumerate(zip(starts, lengths, strict=True)):
            active[first : first + length][: onsets[i]] = False
    return Steps(feats, norm.q(q_all), norm.a(a_all), active, np.repeat(starts, lengths))
