"""Input checks and reshaping shared by the tests: one value per participant, wide tables.

Missing values: a participant with a missing value in any condition is dropped
from the test (listwise), and the number dropped is kept in the result. A test
needs at least :data:`~analysis.stats.errors.MIN_PARTICIPANTS` complete
participants.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import pandas as pd

from analysis.stats.errors import (
    ALTERNATIVES,
    MIN_PARTICIPANTS,
    DegenerateDataError,
    InsufficientDataError,
    StatsError,
)

# Column names of the long tables handed to pingouin (unlikely to collide with levels).
DV, WITHIN, SUBJECT = "__dv__", "__within__", "__subject__"


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence the deprecation noise pingouin raises under recent pandas."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)
        yield


def check_alternative(alternative: str, name: str) -> None:
    """Raise :class:`StatsError` for an alternative that is not one of :data:`ALTERNATIVES`."""
    if alternative not in ALTERNATIVES:
        raise StatsError(
            f"{name}: unknown alternative {alternative!r} (known: {', '.join(ALTERNATIVES)})"
        )


def check_alpha(alpha: float, name: str) -> None:
    """Raise :class:`StatsError` for a level outside (0, 1)."""
    if not 0.0 < alpha < 1.0:
        raise StatsError(f"{name}: alpha must lie in (0, 1), got {alpha}")


def _vector(values: Any, name: str, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise StatsError(f"{name}: {what} must be one-dimensional, got shape {array.shape}")
    return array


def single(values: Any, name: str) -> tuple[np.ndarray, int]:
    """The finite values, and how many were dropped."""
    x = _vector(values, name, "values")
    keep = np.isfinite(x)
    n = int(keep.sum())
    if n < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {n} finite value(s) of {x.size}, need at least {MIN_PARTICIPANTS}"
        )
    return x[keep], int(x.size - n)


def require_columns(frame: pd.DataFrame, columns: Sequence[str], name: str) -> None:
    """Raise :class:`StatsError` naming the columns ``frame`` lacks."""
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise StatsError(
            f"{name}: missing column(s) {', '.join(map(repr, missing))} "
            f"(columns: {', '.join(map(str, frame.columns))})"
        )


def wide(
    frame: pd.DataFrame, dv: str, within: str, subject: str, name: str
) -> tuple[pd.DataFrame, list[str]]:
    """Subjects x conditions, complete subjects only, and the ids of the dropped ones."""
    require_columns(frame, [dv, within, subject], name)
    duplicated = frame.duplicated([subject, within], keep=False)
    if duplicated.any():
        first = frame[duplicated].iloc[0]
        who, level = first[subject], first[within]
        k = int(((frame[subject] == who) & (frame[within] == level)).sum())
        raise StatsError(
            f"{name}: {k} rows for {subject}={who!r}, {within}={level!r}; expected one per "
            "participant and condition (aggregate the trials first)"
        )
    levels = list(pd.unique(frame[within]))
    table = frame.pivot(index=subject, columns=within, values=dv).reindex(columns=levels)
    table = table.astype(float)
    complete = table.notna().all(axis=1)
    dropped = [str(s) for s in table.index[~complete]]
    table = table[complete]
    if len(levels) < 2:
        raise InsufficientDataError(f"{name}: {len(levels)} condition(s) in {within!r}, need 2+")
    if len(table) < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {len(table)} participant(s) with every condition of {within!r}, "
            f"need at least {MIN_PARTICIPANTS}"
        )
    return table, dropped


def long(table: pd.DataFrame) -> pd.DataFrame:
    """A wide table in the long format pingouin reads (:data:`DV`, :data:`WITHIN`...)."""
    data = table.to_numpy(dtype=float)
    n, k = data.shape
    return pd.DataFrame(
        {
            SUBJECT: np.repeat(np.arange(n), k),
            WITHIN: np.tile(np.arange(k), n),
            DV: data.ravel(),
        }
    )


def check_not_constant(d: np.ndarray, name: str, what: str) -> None:
    """Raise :class:`DegenerateDataError` if every value of ``d`` is the same."""
    if np.ptp(d) == 0.0:
        raise DegenerateDataError(f"{name}: every {what} equals {d[0]:g}; the test is undefined")
