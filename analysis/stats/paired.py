"""Paired comparisons of two conditions: t-test or Wilcoxon signed-rank, chosen by normality.

Sign conventions: differences are ``a - b``; the rank-biserial correlation is
positive when ``a`` tends to exceed ``b``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pingouin as pg
from scipy import stats as sps

from analysis.stats.checks import (
    check_alpha,
    check_alternative,
    check_not_constant,
    paired,
    quiet,
)
from analysis.stats.details import Dropped, Interval, PairedDetails
from analysis.stats.errors import Alternative
from analysis.stats.results import TestResult
from analysis.stats.wording import apa_report, direction_verdict


def t_paired(
    x: np.ndarray, y: np.ndarray, alternative: str, alpha: float
) -> tuple[float, float, float, float, float, Interval]:
    """Paired t-test of ``x - y``: t, df, p, dz, Hedges g and the ``1 - alpha`` CI of the mean."""
    with quiet():
        row = pg.ttest(x, y, paired=True, alternative=alternative).iloc[0]
        hedges = float(pg.compute_effsize(x, y, paired=True, eftype="hedges"))
    d = x - y
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(1.0 - alpha)
    dz = float(np.mean(d) / np.std(d, ddof=1))
    interval = Interval(float(ci.low), float(ci.high), 1.0 - alpha)
    return float(row["T"]), float(row["dof"]), float(row["p_val"]), dz, hedges, interval


def wilcoxon(x: np.ndarray, alternative: str) -> tuple[float, float, float]:
    """Wilcoxon signed-rank of ``x`` (differences) against 0: W, p and the signed r_rb."""
    with quiet():
        row = pg.wilcoxon(x, alternative=alternative, correction=False).iloc[0]
    rbc = float(row["RBC"])
    if alternative == "less":  # pingouin flips the sign for "less"; keep r > 0 <=> x > 0
        rbc = -rbc
    return float(row["W_val"]), float(row["p_val"]), rbc


def signed_direction(rbc: float, alternative: str) -> float:
    """The direction a verdict names: the sign of r, or the one-sided alternative's."""
    return rbc if alternative == "two-sided" else (-1.0 if alternative == "less" else 1.0)


def paired_comparison(
    a: Any,
    b: Any,
    *,
    comparison: str,
    labels: tuple[str, str] = ("a", "b"),
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    measure: str = "value",
    normality_alpha: float = 0.05,
) -> TestResult:
    """Paired t-test or Wilcoxon signed-rank test of ``a - b``, chosen by normality.

    Both tests run; a Shapiro-Wilk test of the differences picks one (p below
    ``normality_alpha`` picks the Wilcoxon test) and the details hold the other's
    statistic and p-value.

    Args:
        a: One value per participant in the first condition.
        b: The same participants' values in the second condition, aligned with ``a``.
        comparison: What is compared, in words.
        labels: Names of the two conditions, used in the verdict.
        alpha: Significance level of the verdict.
        alternative: ``"less"`` tests whether ``a`` is below ``b``.
        measure: Name of the measure in the verdict, e.g. ``"effort"``.
        normality_alpha: Level of the Shapiro-Wilk test that picks the test.

    Returns:
        The chosen test: effect dz (Hedges g in the details) for the t-test, the
        matched-pairs rank-biserial correlation for the Wilcoxon test; the CI is
        the t interval of the mean difference.

    Raises:
        StatsError: On arrays that do not pair up or an unknown alternative.
        InsufficientDataError: With fewer than 3 complete pairs.
        DegenerateDataError: If every difference is the same.
    """
    name = "paired_comparison"
    check_alternative(alternative, name)
    check_alpha(alpha, name)
    x, y, n_dropped = paired(a, b, name)
    d = x - y
    check_not_constant(d, name, "difference a - b")
    normality_p = float(sps.shapiro(d).pvalue)
    t, dof, p_t, dz, hedges, ci = t_paired(x, y, alternative, alpha)
    w, p_w, rbc = wilcoxon(d, alternative)
    use_wilcoxon = normality_p < normality_alpha
    details = PairedDetails(
        normality_p=normality_p,
        mean_a=float(np.mean(x)),
        mean_b=float(np.mean(y)),
        mean_diff=float(np.mean(d)),
        sd_diff=float(np.std(d, ddof=1)),
        median_diff=float(np.median(d)),
        dz=dz,
        hedges_g=hedges,
        r_rb=rbc,
        t=t,
        t_df=dof,
        t_p=p_t,
        wilcoxon_w=w,
        wilcoxon_p=p_w,
        chosen="Wilcoxon (differences not normal)"
        if use_wilcoxon
        else "t-test (differences normal)",
    )
    la, lb = labels
    common: dict[str, Any] = {
        "comparison": comparison,
        "p_corrected": None,
        "n": x.size,
        "alpha": alpha,
        "alternative": alternative,
        "ci": ci,
        "details": details,
        "dropped": Dropped(n_dropped),
    }
    if use_wilcoxon:
        direction = signed_direction(rbc, alternative)
        return TestResult(
            test="Wilcoxon signed-rank",
            statistic=w,
            df=None,
            p=p_w,
            effect="r_rb",
            effect_size=rbc,
            verdict=direction_verdict(la, lb, measure, direction, p_w, alpha, alternative),
            report=apa_report("W", w, None, p_w, "r_rb", rbc),
            **common,
        )
    return TestResult(
        test="paired t-test",
        statistic=t,
        df=(dof,),
        p=p_t,
        effect="dz",
        effect_size=dz,
        verdict=direction_verdict(la, lb, measure, dz, p_t, alpha, alternative),
        report=apa_report("t", t, (dof,), p_t, "dz", dz),
        **common,
    )
