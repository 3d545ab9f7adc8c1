"""Interval coverage decided with exact binomial statistics.

A recovery counts, per parameter, how many of the identified participants'
95 % intervals hold the true value. :func:`coverage_test` gives that share with
its exact (Clopper-Pearson) 95 % confidence interval and the one-sided exact
binomial test of "the coverage is below :data:`NOMINAL`": a small p-value says the
intervals are too narrow (or the estimates biased); a large one says the count is
consistent with honest intervals, which with 20 participants is a weak statement
(the Clopper-Pearson interval says how weak).
"""

from __future__ import annotations

from typing import Any

from scipy import stats

NOMINAL = 0.95
"""The intervals' nominal coverage."""

ALPHA = 0.05
"""Level of the one-sided test."""


def coverage_test(covered: int, n: int, nominal: float = NOMINAL) -> dict[str, Any]:
    """Coverage, its Clopper-Pearson 95 % CI and the exact one-sided binomial test.

    Args:
        covered: Intervals that hold the truth.
        n: Intervals.
        nominal: The coverage the intervals claim.

    Returns:
        ``coverage``, ``ci_low``, ``ci_high``, ``p_below`` (p-value of H1: coverage <
        nominal) and ``verdict`` (``below nominal`` if ``p_below < ALPHA``, else
        ``consistent``; ``no intervals`` if ``n == 0``).

    Raises:
        ValueError: If the counts are impossible.
    """
    if n < 0 or not 0 <= covered <= n:
        raise ValueError(f"coverage counts must satisfy 0 <= covered <= n, got {covered}/{n}")
    if n == 0:
        nan = float("nan")
        return {
            "coverage": nan,
            "ci_low": nan,
            "ci_high": nan,
            "p_below": nan,
            "verdict": "no intervals",
        }
    test = stats.binomtest(covered, n, nominal, alternative="less")
    ci = stats.binomtest(covered, n).proportion_ci(0.95, method="exact")
    p = float(test.pvalue)
    return {
        "coverage": covered / n,
        "ci_low": float(ci.low),
        "ci_high": float(ci.high),
        "p_below": p,
        "verdict": "below nominal" if p < ALPHA else "consistent",
    }
