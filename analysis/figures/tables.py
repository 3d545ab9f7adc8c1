"""What the study figures read from a run: its tables, phases and conditions in order."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from analysis.figures.style import FigureError
from analysis.load import Run


def trials_of(data: Run | pd.DataFrame) -> pd.DataFrame:
    """The trials table of a run (or the table itself)."""
    return data.trials if isinstance(data, Run) else data


def require(table: pd.DataFrame, columns: Iterable[str], what: str) -> None:
    """Raise :class:`FigureError` if ``table`` lacks a column or is empty."""
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise FigureError(f"the {what} table lacks columns {missing}")
    if table.empty:
        raise FigureError(f"the {what} table is empty")


def ordered(values: Iterable[Any], preferred: Sequence[str] = ()) -> list[str]:
    """Distinct values, those in ``preferred`` first in its order, then by appearance."""
    seen = list(dict.fromkeys(str(v) for v in values))
    return [v for v in preferred if v in seen] + [v for v in seen if v not in preferred]


def phase_conditions(data: Run | pd.DataFrame, trials: pd.DataFrame, phase: str) -> list[str]:
    """Conditions of ``phase``, in the protocol's order where the run records one."""
    preferred: list[str] = []
    if isinstance(data, Run):
        for entry in data.protocol.get("phases", []):
            if entry.get("name") == phase:
                preferred = [str(c) for c in entry.get("conditions", [])]
    return ordered(trials.loc[trials["phase"] == phase, "condition"], preferred)


def phases_of(data: Run | pd.DataFrame, trials: pd.DataFrame) -> list[str]:
    """Phases of the run in protocol order (of the table: by appearance)."""
    return list(data.phases) if isinstance(data, Run) else ordered(trials["phase"])


def with_trial_info(steps: pd.DataFrame, trials: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    """The steps with the given columns of their trial."""
    info = trials[["participant", "trial_id", *columns]].astype({"participant": str})
    frame = steps.astype({"participant": str, "trial_id": str})
    return frame.merge(info.astype({"trial_id": str}), on=["participant", "trial_id"])


def mean_ci(values: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Mean and half-width of its Student-t confidence interval, NaN ignored.

    Args:
        values: Samples.
        level: Confidence level.

    Returns:
        ``(mean, half_width)``; the half width is NaN with fewer than two samples.
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    if x.size == 1:
        return float(x[0]), math.nan
    sem = float(np.std(x, ddof=1)) / math.sqrt(x.size)
    return float(np.mean(x)), float(stats.t.ppf(0.5 + level / 2, x.size - 1)) * sem


def participant_means(trials: pd.DataFrame, value: str = "effort") -> pd.DataFrame:
    """Mean of ``value`` per participant, phase and condition (NaN ignored).

    Args:
        trials: The trials table.
        value: The column to average.

    Returns:
        Columns ``participant``, ``phase``, ``condition`` and ``value``.
    """
    require(trials, ["participant", "phase", "condition", value], "trials")
    frame = trials[["participant", "phase", "condition"]].astype(str)
    frame[value] = pd.to_numeric(trials[value], errors="coerce").astype(float)
    return (
        frame.groupby(["participant", "phase", "condition"], sort=False)[value].mean().reset_index()
    )
