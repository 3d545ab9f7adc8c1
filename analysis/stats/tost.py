"""Tests of "no worse than" and "the same as": non-inferiority and TOST equivalence.

Both test the paired differences ``a - b`` against a margin; the confidence
interval of the mean difference has level ``1 - 2 alpha`` (the interval whose
bound decides a one-sided test at ``alpha``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pingouin as pg
from scipy import stats as sps
from statsmodels.stats.weightstats import ttost_paired

from analysis.stats.checks import check_alpha, check_not_constant, paired, quiet
from analysis.stats.details import (
    Dropped,
    EquivalenceDetails,
    Interval,
    NonInferiorityDetails,
)
from analysis.stats.errors import Alternative, StatsError
from analysis.stats.paired import wilcoxon
from analysis.stats.results import TestResult
from analysis.stats.wording import equivalence_verdict, non_inferiority_verdict, tost_report


def _differences(
    a: Any, b: Any, name: str, alpha: float, what: str, value: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The paired arrays, their differences a - b and the pairs dropped, after the checks.

    Raises:
        StatsError: On a bad alpha, a ``value`` (margin or bound) that is not
            positive, or arrays that do not pair up.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    check_alpha(alpha, name)
    if not (math.isfinite(value) and value > 0):
        raise StatsError(f"{name}: {what} must be a positive number, got {value}")
    x, y, n_dropped = paired(a, b, name)
    d = x - y
    check_not_constant(d, name, "difference a - b")
    return x, y, d, n_dropped


def non_inferiority(
    a: Any,
    b: Any,
    *,
    margin: float,
    comparison: str,
    labels: tuple[str, str] = ("a", "b"),
    alpha: float = 0.05,
    measure: str = "value",
    lower_is_better: bool = True,
    n_boot: int = 2000,
    seed: int = 0,
) -> TestResult:
    """One-sided test that ``a`` is no worse than ``b`` by more than ``margin``.

    With ``lower_is_better`` (effort, time) the null hypothesis is
    ``mean(a - b) >= margin`` and the alternative ``mean(a - b) < margin``: a
    paired t-test of the differences shifted by the margin (the relevant half of
    a TOST). The result's CI is the ``1 - 2 alpha`` interval of the mean
    difference (non-inferiority holds iff its bound lies inside the margin); the
    details hold a percentile bootstrap interval of the same level and a Wilcoxon
    test of the shifted differences as a check that does not assume normality.

    Args:
        a: One value per participant with the new condition.
        b: The same participants' values with the reference condition.
        margin: Largest difference still counted as "no worse" [units of the values],
            positive.
        comparison: What is compared, in words.
        labels: Names of the two conditions, used in the verdict.
        alpha: One-sided significance level.
        measure: Name of the measure in the verdict.
        lower_is_better: Whether lower values are better.
        n_boot: Bootstrap resamples.
        seed: Seed of the bootstrap's generator.

    Returns:
        The t-test result; effect dz of the unshifted differences, the shifted one
        (``(mean - margin) / sd``) in the details.

    Raises:
        StatsError: On a margin that is not positive, or arrays that do not pair up.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    name = "non_inferiority"
    x, y, d, n_dropped = _differences(a, b, name, alpha, "margin", margin)
    alternative: Alternative = "less" if lower_is_better else "greater"
    shift = margin if lower_is_better else -margin
    with quiet():
        row = pg.ttest(d, shift, alternative=alternative).iloc[0]
    t, dof, p = float(row["T"]), float(row["dof"]), float(row["p_val"])
    mean, sd = float(np.mean(d)), float(np.std(d, ddof=1))
    level = 1.0 - 2.0 * alpha
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(level)
    boot = sps.bootstrap(
        (d,),
        np.mean,
        confidence_level=level,
        n_resamples=n_boot,
        method="percentile",
        rng=np.random.default_rng(seed),
    ).confidence_interval
    _, p_w, _ = wilcoxon(d - shift, alternative)
    details = NonInferiorityDetails(
        margin=float(margin),
        lower_is_better=lower_is_better,
        mean_a=float(np.mean(x)),
        mean_b=float(np.mean(y)),
        mean_diff=mean,
        sd_diff=sd,
        dz_shifted=(mean - shift) / sd,
        boot_ci=Interval(float(boot.low), float(boot.high), level),
        normality_p=float(sps.shapiro(d).pvalue),
        wilcoxon_shifted_p=p_w,
    )
    la, lb = labels
    verdict = non_inferiority_verdict(
        la,
        lb,
        measure,
        mean=mean,
        bound=float(ci.high) if lower_is_better else float(ci.low),
        lower_is_better=lower_is_better,
        level=level,
        margin=margin,
        p=p,
        alpha=alpha,
    )
    return TestResult(
        test="TOST non-inferiority",
        comparison=comparison,
        statistic=t,
        df=(dof,),
        p=p,
        p_corrected=None,
        effect="dz",
        effect_size=mean / sd,
        n=x.size,
        verdict=verdict,
        report=tost_report(t, dof, p, mean, level, ci.low, ci.high, f"margin = {margin:g}"),
        alpha=alpha,
        alternative=alternative,
        ci=Interval(float(ci.low), float(ci.high), level),
        details=details,
        dropped=Dropped(n_dropped),
    )


def equivalence(
    a: Any,
    b: Any,
    *,
    bound: float,
    comparison: str,
    labels: tuple[str, str] = ("a", "b"),
    alpha: float = 0.05,
    measure: str = "value",
) -> TestResult:
    """Two one-sided tests (TOST) that ``mean(a - b)`` lies within ``(-bound, bound)``.

    Both one-sided tests come from statsmodels' ``ttost_paired``.

    Args:
        a: One value per participant in the first condition.
        b: The same participants' values in the second condition.
        bound: Half-width of the equivalence region [units of the values], positive.
        comparison: What is compared, in words.
        labels: Names of the two conditions, used in the verdict.
        alpha: Level of each one-sided test.
        measure: Name of the measure in the verdict.

    Returns:
        The TOST result: the p-value is the larger of the two one-sided p-values and
        the statistic the t of that test; both tests are in the details.

    Raises:
        StatsError: On a bound that is not positive, or arrays that do not pair up.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    name = "equivalence"
    x, y, d, n_dropped = _differences(a, b, name, alpha, "bound", bound)
    p, (t_low, p_low, dof), (t_high, p_high, _) = ttost_paired(x, y, -bound, bound)
    p, t_low, p_low, t_high, p_high = map(float, (p, t_low, p_low, t_high, p_high))
    t = t_low if p_low >= p_high else t_high
    mean, sd = float(np.mean(d)), float(np.std(d, ddof=1))
    level = 1.0 - 2.0 * alpha
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(level)
    low, high = float(ci.low), float(ci.high)
    details = EquivalenceDetails(
        bound=float(bound),
        t_lower=t_low,
        p_lower=p_low,
        t_upper=t_high,
        p_upper=p_high,
        mean_diff=mean,
        sd_diff=sd,
    )
    la, lb = labels
    verdict = equivalence_verdict(
        la, lb, measure, mean=mean, low=low, high=high, level=level, bound=bound, p=p, alpha=alpha
    )
    return TestResult(
        test="TOST equivalence",
        comparison=comparison,
        statistic=t,
        df=(float(dof),),
        p=p,
        p_corrected=None,
        effect="dz",
        effect_size=mean / sd,
        n=x.size,
        verdict=verdict,
        report=tost_report(t, float(dof), p, mean, level, low, high, f"bounds = ±{bound:g}"),
        alpha=alpha,
        ci=Interval(low, high, level),
        details=details,
        dropped=Dropped(n_dropped),
    )
