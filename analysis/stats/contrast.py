"""One-sample tests of a per-participant contrast: the building block of every decision rule.

Each hypothesis test of the plan is a contrast of a participant's condition
means, e.g. ``new - ref`` or ``new - 0.8 ref - 0.2 noassist`` (non-inferiority
as a share of the reference's benefit), tested against 0. The pre-specified
test (one-sample t or Wilcoxon signed-rank) decides; the other is computed too
and kept as the sensitivity analysis. No normality pre-test chooses between
them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats as sps

from analysis.stats.checks import check_alpha, check_alternative, check_not_constant, single
from analysis.stats.details import ContrastDetails, Dropped, Interval
from analysis.stats.errors import Alternative, StatsError
from analysis.stats.results import TestResult
from analysis.stats.wording import apa_report, number, p_clause

CONTRAST_TESTS: tuple[str, ...] = ("t", "wilcoxon")
"""The tests :func:`contrast_test` can pre-specify."""


def ci_level(alpha: float, alternative: str) -> float:
    """Level of the interval whose bound decides the test: ``1 - 2α`` one-sided, else ``1 - α``."""
    return 1.0 - 2.0 * alpha if alternative != "two-sided" else 1.0 - alpha


def signed_rank(d: np.ndarray, alternative: str) -> tuple[float, float, float]:
    """Wilcoxon signed-rank test of ``d`` against 0: W+ (positive rank sum), p, r_rb."""
    result = sps.wilcoxon(d, alternative=alternative, zero_method="wilcox")
    nonzero = d[d != 0]
    ranks = sps.rankdata(np.abs(nonzero))
    plus, total = float(ranks[nonzero > 0].sum()), float(ranks.sum())
    r_rb = (2.0 * plus - total) / total if total > 0 else 0.0
    return plus, float(result.pvalue), r_rb


def contrast_test(
    values: Any,
    *,
    comparison: str,
    contrast: str,
    claim: str,
    test: str = "t",
    alpha: float = 0.025,
    alternative: Alternative = "less",
    sensitivity: str = "",
    margin_units: float = float("nan"),
) -> TestResult:
    """Test whether a per-participant contrast lies below (or above) 0.

    Args:
        values: One contrast value per participant; NaN values are dropped.
        comparison: What is compared, in words.
        contrast: The contrast as a formula, e.g. ``"sari - 1.2 bayes"``.
        claim: What a significant result shows, e.g. ``"sari is non-inferior to bayes"``.
        test: The pre-specified test, ``"t"`` or ``"wilcoxon"``.
        alpha: Level of the test (one-sided when ``alternative`` is).
        alternative: ``"less"`` (the claim is a contrast below 0), ``"greater"`` or
            ``"two-sided"``.
        sensitivity: Further sensitivity lines kept in the details.
        margin_units: The margin in units of the dependent variable, if any.

    Returns:
        The pre-specified test's result; its CI is the t interval of the mean
        contrast at level ``1 - 2α`` (one-sided) or ``1 - α``.

    Raises:
        StatsError: On an unknown test or alternative.
        InsufficientDataError: With fewer than 3 finite values.
        DegenerateDataError: If every value is the same.
    """
    name = "contrast_test"
    if test not in CONTRAST_TESTS:
        raise StatsError(f"{name}: unknown test {test!r} (known: {', '.join(CONTRAST_TESTS)})")
    check_alternative(alternative, name)
    check_alpha(alpha, name)
    d, n_dropped = single(values, name)
    check_not_constant(d, name, "contrast value")
    t_res = sps.ttest_1samp(d, 0.0, alternative=alternative)
    t, t_p, df = float(t_res.statistic), float(t_res.pvalue), float(d.size - 1)
    w, w_p, r_rb = signed_rank(d, alternative)
    mean, sd = float(np.mean(d)), float(np.std(d, ddof=1))
    level = ci_level(alpha, alternative)
    ci_raw = sps.ttest_1samp(d, 0.0).confidence_interval(level)
    ci = Interval(float(ci_raw.low), float(ci_raw.high), level)
    details = ContrastDetails(
        contrast=contrast,
        mean=mean,
        sd=sd,
        median=float(np.median(d)),
        t=t,
        t_df=df,
        t_p=t_p,
        wilcoxon_w=w,
        wilcoxon_p=w_p,
        r_rb=r_rb,
        prespecified=test,
        sensitivity=sensitivity,
        margin_units=margin_units,
    )
    p = t_p if test == "t" else w_p
    shown = "shown" if p < alpha else "not shown"
    interval = f"{level:.0%} CI [{number(ci.low, 3)}, {number(ci.high, 3)}]"
    if test == "t":
        head = apa_report("t", t, (df,), t_p, "dz", mean / sd)
        kind, statistic, effect, size, dof = "one-sample t-test", t, "dz", mean / sd, (df,)
    else:
        head = apa_report("W", w, None, w_p, "r_rb", r_rb)
        kind, statistic, effect, size, dof = "Wilcoxon signed-rank", w, "r_rb", r_rb, None
    return TestResult(
        test=kind,
        comparison=comparison,
        statistic=statistic,
        df=dof,
        p=p,
        p_corrected=None,
        effect=effect,
        effect_size=size,
        n=d.size,
        verdict=f"{claim}: {shown} ({p_clause(p)})",
        report=f"{head}; mean {contrast} = {number(mean, 3)}, {interval}",
        alpha=alpha,
        alternative=alternative,
        ci=ci,
        details=details,
        dropped=Dropped(n_dropped),
    )
