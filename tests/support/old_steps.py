"""History summaries and step stacking as they were at main 253ba0b: oracles of tests/test_stack.py.

One summary array per interaction, concatenated afterwards.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.signal import lfilter

from assist.history import DECAYS, FEATURES, N_JOINTS, Normalizer
from assist.steps import Pair, Steps


def _inputs(norm: Normalizer, q: np.ndarray, a_h: np.ndarray) -> np.ndarray:
    return np.concatenate([norm.q(q), norm.a(a_h)], axis=-1)


def old_batch_features(norm: Normalizer, q: np.ndarray, a_h: np.ndarray) -> np.ndarray:
    """History summaries *before* each step of a recorded interaction.

    Row ``k`` summarizes the human's input steps ``0 .. k-1`` (row 0 is the empty
    history), i.e. what the assistant knows when it acts at step ``k``.

    Args:
        norm: Scaling of the inputs.
        q: Joint positions (T, 7) [rad].
        a_h: Human commands (T, 7) [rad/s]; all-zero rows are idle.

    Returns:
        Summaries (T, :data:`FEATURES`).
    """
    x = _inputs(norm, q, a_h)
    active = np.any(a_h != 0.0, axis=1)
    xa = x[active]
    # Filter the sequence of input steps only, then hold each value over idle steps:
    # state_j = d * state_(j-1) + (1 - d) * x_j from a zero state, per decay d (the
    # same products and sums as the step-by-step recursion, so equal bit for bit; tested)
    if len(xa):
        filtered = np.concatenate([lfilter([1.0 - d], [1.0, -d], xa, axis=0) for d in DECAYS], 1)
    else:
        filtered = np.zeros((0, 2 * N_JOINTS * len(DECAYS)))
    tail = np.log1p(np.arange(1, len(xa) + 1))[:, None] / 5.0
    after = np.concatenate([filtered, tail], axis=1)
    # index of the last input step strictly before k
    count_before = np.concatenate([[0], np.cumsum(active)[:-1]])
    out = np.zeros((len(q), FEATURES))
    has = count_before > 0
    out[has] = after[count_before[has] - 1]
    return out


def old_stack(
    norm: Normalizer, pairs: Sequence[Pair], onsets: Sequence[int] | None = None
) -> Steps:
    """Stack interactions; with ``onsets``, steps before each onset count as inactive."""
    feats, qs, acts, active, start = [], [], [], [], []
    offset = 0
    for i, (q, a_h) in enumerate(pairs):
        feats.append(old_batch_features(norm, q, a_h))
        qs.append(norm.q(q))
        acts.append(norm.a(a_h))
        mask = np.any(a_h != 0.0, axis=1)
        if onsets is not None:
            mask[: onsets[i]] = False
        active.append(mask)
        start.append(np.full(len(q), offset))
        offset += len(q)
    return Steps(*(np.concatenate(x) for x in (feats, qs, acts, active, start)))
