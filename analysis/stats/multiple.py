"""A family of tests: the Holm correction."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from statsmodels.stats.multitest import multipletests

from analysis.stats.results import TestResult
from analysis.stats.wording import holm_wording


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
