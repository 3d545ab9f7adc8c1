"""Families of tests: the Holm correction and pairwise post hoc tests.

:func:`posthoc_wilcoxon` keeps its own loop over pingouin's ``wilcoxon`` rather
than ``pg.pairwise_tests``: the latter gives no rank-biserial correlation, the
effect size every paired rank test here reports.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pandas as pd
from statsmodels.stats.multitest import multipletests

from analysis.stats.checks import check_alternative, check_not_constant, wide
from analysis.stats.details import Dropped, PosthocDetails
from analysis.stats.errors import Alternative
from analysis.stats.paired import signed_direction, wilcoxon
from analysis.stats.results import TestResult
from analysis.stats.wording import apa_report, direction_verdict, holm_wording


def holm(results: Sequence[TestResult]) -> list[TestResult]:
    """Holm-Bonferroni correction of a family of tests.

    Fills ``p_corrected``, appends the corrected p to each report and, when the
    correction removes a test's significance (at the test's own ``alpha``),
    says so in its verdict. Tests with a NaN p-value are left out of the family
    and keep ``p_corrected`` NaN.

    Args:
        results: The family, in any order.

    Returns:
        The same tests, in the same order, corrected.
    """
    ps = np.array([r.p for r in results], dtype=float)
    finite = np.isfinite(ps)
    corrected = np.full(ps.shape, np.nan)
    if finite.any():
        corrected[finite] = multipletests(ps[finite], method="holm")[1]
    out = []
    for result, p_holm in zip(results, corrected, strict=True):
        verdict, report = result.verdict, result.report
        if math.isfinite(p_holm):
            verdict, report = holm_wording(verdict, report, result.p, p_holm, result.alpha)
        out.append(replace(result, p_corrected=p_holm, verdict=verdict, report=report))
    return out


def posthoc_wilcoxon(
    frame: pd.DataFrame,
    dv: str,
    within: str,
    subject: str,
    *,
    alpha: float = 0.05,
    alternative: Alternative = "two-sided",
    measure: str | None = None,
) -> list[TestResult]:
    """Pairwise Wilcoxon signed-rank tests between the conditions, Holm-corrected.

    Args:
        frame: Long format, one row per participant and condition.
        dv: Column of the dependent variable.
        within: Column of the condition.
        subject: Column of the participant.
        alpha: Significance level of the verdicts.
        alternative: Alternative of each test of ``first - second`` (conditions in
            order of appearance).
        measure: Name of the measure in the verdicts; ``dv`` by default.

    Returns:
        One result per pair of conditions, ``p_corrected`` filled, ``conditions``
        naming the pair.

    Raises:
        StatsError: As :func:`analysis.stats.friedman`.
        InsufficientDataError: As :func:`analysis.stats.friedman`.
        DegenerateDataError: If the differences of a pair are all the same.
    """
    name = "posthoc_wilcoxon"
    check_alternative(alternative, name)
    table, dropped = wide(frame, dv, within, subject, name)
    what = measure or dv
    results = []
    for first, second in itertools.combinations(table.columns, 2):
        d = (table[first] - table[second]).to_numpy()
        check_not_constant(d, name, f"difference {first} - {second}")
        w, p, rbc = wilcoxon(d, alternative)
        direction = signed_direction(rbc, alternative)
        results.append(
            TestResult(
                test="Wilcoxon signed-rank",
                comparison=f"{what}: {first} vs {second}",
                statistic=w,
                df=None,
                p=p,
                p_corrected=None,
                effect="r_rb",
                effect_size=rbc,
                n=len(table),
                verdict=direction_verdict(
                    str(first), str(second), what, direction, p, alpha, alternative
                ),
                report=apa_report("W", w, None, p, "r_rb", rbc),
                alpha=alpha,
                alternative=alternative,
                details=PosthocDetails(float(np.median(d))),
                dropped=Dropped(len(dropped), tuple(dropped)),
                conditions=(str(first), str(second)),
            )
        )
    return holm(results)
