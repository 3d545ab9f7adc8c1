"""Questionnaire answers: their differences from the neutral point, Cronbach's α.

The plan tests the differences with :func:`analysis.stats.contrast_test`
(a pre-specified Wilcoxon signed-rank test).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
import pingouin as pg

from analysis.stats.checks import quiet
from analysis.stats.errors import MIN_PARTICIPANTS, InsufficientDataError

LIKERT_DECIMALS = 9
"""Decimals the differences from the reference keep (:func:`likert_differences`)."""


def likert_differences(values: Any, mu: float) -> np.ndarray:
    """``values - mu``, rounded to :data:`LIKERT_DECIMALS` decimals [scale points].

    A participant's score is the mean of a scale's integer answers, so scores lie
    on a grid (thirds for three items) and equal distances above and below the
    neutral point must tie in the signed-rank test. In floating point they do
    not (``13/3 - 4`` is ``0.33333333333333304``, ``4 - 11/3`` is
    ``0.3333333333333335``): every tie would be broken by its sign, the answers
    below neutral ranked higher, and a one-sided test "above neutral" would
    reject too rarely (about 1.3 % instead of 2.5 % at alpha .025 in
    tests/test_survey_responder.py's null). Rounding restores the ties.
    """
    return np.round(np.asarray(values, dtype=float) - float(mu), LIKERT_DECIMALS)


def cronbach_alpha(
    frame_wide: pd.DataFrame, *, ci: float = 0.95
) -> tuple[float, tuple[float, float]]:
    """Cronbach's α of a scale and its confidence interval.

    Args:
        frame_wide: One row per participant, one column per item; participants with
            a missing answer are dropped.
        ci: Level of the confidence interval.

    Returns:
        α and its ``ci`` interval (pingouin's F-based interval, rounded to 3 decimals);
        NaN when the total score does not vary.

    Raises:
        InsufficientDataError: With fewer than 2 items or 3 complete participants.
    """
    name = "cronbach_alpha"
    table = frame_wide.apply(pd.to_numeric, errors="coerce").dropna(axis=0, how="any")
    if table.shape[1] < 2:
        raise InsufficientDataError(f"{name}: {table.shape[1]} item(s), need at least 2")
    if len(table) < MIN_PARTICIPANTS:
        raise InsufficientDataError(
            f"{name}: {len(table)} complete participant(s), need at least {MIN_PARTICIPANTS}"
        )
    if float(table.sum(axis=1).var(ddof=1)) == 0.0:
        return math.nan, (math.nan, math.nan)
    with quiet(), np.errstate(divide="ignore", invalid="ignore"):
        value, interval = pg.cronbach_alpha(data=table, ci=ci, nan_policy="listwise")
    return float(value), (float(interval[0]), float(interval[1]))
