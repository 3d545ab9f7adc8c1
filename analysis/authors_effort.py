"""The effort measures of the paper's authors' analysis code (not the paper's text).

Their scripts score a trial by how far the human moved the arm, weighted by the
human's share of the blend, on their logs sampled every :data:`LOG_PERIOD`:

- ``authors_effort`` [rad]: over every window of :data:`LOOKAHEAD` samples (0.5 s),
  ``sum (1 - (beta_k + beta_{k+5}) / 2) * ||q_{k+5} - q_k||_1`` (their parts 2 and 3
  and their simulations);
- ``authors_command_effort`` [rad/s]: ``sum over t >= START of (1 - beta) * ||a_H||_1``
  on the same samples (their part 1).

:func:`analysis.metrics.trial_metrics` adds both as columns.
"""

from __future__ import annotations

import numpy as np

LOG_PERIOD = 0.1
"""Period [s] at which the authors logged their trials (their effort reads those samples)."""
LOOKAHEAD = 5
"""Samples spanned by one window of the authors' effort (0.5 s at their rate)."""
START = 2.0
"""Time [s] before which their part-1 effort counts nothing (their human-only start)."""


def authors_efforts(
    t: np.ndarray,
    q: np.ndarray,
    a_h: np.ndarray,
    beta: np.ndarray,
    starts: np.ndarray,
    dt: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``authors_effort`` and ``authors_command_effort`` of every trial.

    Args:
        t: Time of each step since its trial's start [s].
        q: Joint positions of each step [rad], shape (steps, 7).
        a_h: The human's joint-velocity command of each step [rad/s], shape (steps, 7).
        beta: Arbitration weight of each step [-].
        starts: Index of each trial's first step (steps in trial order).
        dt: Control period of each trial [s].

    Returns:
        The two measures, one value per trial.
    """
    ends = np.r_[starts[1:], len(t)]
    motion = np.zeros(len(starts))
    command = np.zeros(len(starts))
    for i, (a, b) in enumerate(zip(starts, ends, strict=True)):
        stride = max(1, round(LOG_PERIOD / dt[i]))
        idx = np.arange(a, b, stride)
        k = LOOKAHEAD
        if len(idx) > k:
            moved = np.abs(q[idx[k:]] - q[idx[:-k]]).sum(axis=1)
            share = 1.0 - 0.5 * (beta[idx[:-k]] + beta[idx[k:]])
            motion[i] = float(np.sum(share * moved))
        late = idx[t[idx] >= START]
        command[i] = float(np.sum((1.0 - beta[late]) * np.abs(a_h[late]).sum(axis=1)))
    return motion, command
