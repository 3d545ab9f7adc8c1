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

from assist.history import Normalizer, batch_features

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
    """Stack interactions; with ``onsets``, steps before each onset count as inactive."""
    feats, qs, acts, active, start = [], [], [], [], []
    offset = 0
    for i, (q, a_h) in enumerate(pairs):
        feats.append(batch_features(norm, q, a_h))
        qs.append(norm.q(q))
        acts.append(norm.a(a_h))
        mask = np.any(a_h != 0.0, axis=1)
        if onsets is not None:
            mask[: onsets[i]] = False
        active.append(mask)
        start.append(np.full(len(q), offset))
        offset += len(q)
    return Steps(*(np.concatenate(x) for x in (feats, qs, acts, active, start)))
