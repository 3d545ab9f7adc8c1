"""Tests of questionnaire answers: one-sample Wilcoxon against the neutral point, Cronbach's α."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
import pingouin as pg

from analysis.stats.checks import check_alpha, check_alternative, quiet, single
from analysis.stats.details import Dropped, OneSampleDetails
from analysis.stats.errors import (
    MIN_PARTICIPANTS,
    Alternative,
    DegenerateDataError,
    InsufficientDataError,
)
from analysis.stats.paired import wilcoxon
from analysis.stats.results import TestResult
from analysis.stats.wording import apa_report, one_sample_verdict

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


def one_sample_wilcoxon(
    values: Any,
    *,
    mu: float,
    comparison: str,
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    label: str = "the values",
) -> TestResult:
    """Wilcoxon signed-rank test of ``values - mu`` (e.g. Likert scores vs neutral 4).

    Args:
        values: One value per participant; NaN values are dropped.
        mu: Reference value.
        comparison: What is compared, in words.
        alpha: Significance level of the verdict.
        alternative: ``"greater"`` tests whether the values lie above ``mu``.
        label: Name of the values in the verdict, e.g. ``"recognize ratings"``.

    Returns:
        W, p and the matched-pairs rank-biserial correlation (positive above ``mu``);
        the details' ``dz`` is ``mean(values - mu) / sd``.

    Raises:
        StatsError: On an unknown alternative.
        InsufficientDataError: With fewer than 3 finite values.
        DegenerateDataError: If every value equals ``mu``.
    """
    name = "one_sample_wilcoxon"
    check_alternative(alternative, name)
    check_alpha(alpha, name)
    x, n_dropped = single(values, name)
    d = likert_differences(x, mu)
    if not np.any(d != 0.0):
        raise DegenerateDataError(f"{name}: every value equals mu = {mu:g}; the test is undefined")
    w, p, rbc = wilcoxon(d, alternative)
    sd = float(np.std(d, ddof=1))
    median = float(np.median(x))
    below = rbc < 0 if alternative == "two-sided" else alternative == "less"
    return TestResult(
        test="one-sample Wilcoxon",
        comparison=comparison,
        statistic=w,
        df=None,
        p=p,
        p_corrected=None,
        effect="r_rb",
        effect_size=rbc,
        n=x.size,
        verdict=one_sample_verdict(label, mu, median, p, alpha, below),
        report=apa_report("W", w, None, p, "r_rb", rbc),
        alpha=alpha,
        alternative=alternative,
        details=OneSampleDetails(
            mu=float(mu),
            median=median,
            mean=float(np.mean(x)),
            dz=float(np.mean(d)) / sd if sd > 0 else math.nan,
        ),
        dropped=Dropped(n_dropped),
    )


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
