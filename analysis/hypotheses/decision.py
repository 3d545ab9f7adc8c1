"""The pieces of every decision rule: margin contrasts, tests against No Assist, the rule itself.

Every decision test is a one-sample test of a per-participant contrast
(:func:`analysis.stats.contrast_test`); the rule holds when every test is
significant after the plan's correction (and the magnitude criterion holds).
:func:`holm_adjusted` is the correction on arrays, shared with the power
simulation (:mod:`analysis.power`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from scipy import stats as sps

from analysis.plan import HypothesisPlan, LearningRule, Margin, NoninferiorityRule
from analysis.stats import ContrastDetails, TestResult, contrast_test, format_p, holm


def holm_adjusted(p: np.ndarray) -> np.ndarray:
    """Holm-adjusted p-values along the last axis (any leading shape, no NaN)."""
    p = np.asarray(p, dtype=float)
    m = p.shape[-1]
    order = np.argsort(p, axis=-1)
    sorted_p = np.take_along_axis(p, order, axis=-1)
    scaled = np.minimum(1.0, sorted_p * (m - np.arange(m)))
    running = np.maximum.accumulate(scaled, axis=-1)
    out = np.empty_like(running)
    np.put_along_axis(out, order, running, axis=-1)
    return out


def margin_contrast(margin: Margin, new: np.ndarray, ref: np.ndarray, na: np.ndarray) -> np.ndarray:
    """Per-participant contrast whose mean is below 0 iff ``new`` is within the margin."""
    w_new, w_ref, w_na = margin.weights()
    return w_new * new + w_ref * ref + w_na * na - margin.offset()


def margin_formula(margin: Margin, new: str, ref: str, na: str) -> str:
    """The contrast in words, e.g. ``"sari - 0.8 bayes - 0.2 noassist"``."""
    w_new, w_ref, w_na = margin.weights()
    text = new
    for w, name in ((w_ref, ref), (w_na, na)):
        if w:
            text += f" {'-' if w < 0 else '+'} {abs(w):g} {name}"
    return text + (f" - {margin.offset():g}" if margin.offset() else "")


def margin_units(margin: Margin, ref: np.ndarray, na: np.ndarray) -> float:
    """The margin in units of the dependent variable (mean over participants)."""
    if margin.kind == "share":
        return float(np.mean(margin.value * (na - ref)))
    if margin.kind == "ratio":
        return float(np.mean((margin.value - 1.0) * ref))
    return margin.value


def _p(h: HypothesisPlan, d: np.ndarray) -> float:
    if h.test == "t":
        return float(sps.ttest_1samp(d, 0.0, alternative=h.alternative).pvalue)
    return float(sps.wilcoxon(d, alternative=h.alternative).pvalue)


def sensitivity_line(
    h: HypothesisPlan, margin: Margin, new: np.ndarray, ref: np.ndarray, na: np.ndarray
) -> str:
    """The pre-specified test at every margin of the plan (uncorrected), registered one marked."""
    rule = h.decision
    # the plan's other values are of its registered margin's kind: a second margin of
    # another kind (H1's ratio beside its share) is reported at its own value only
    others: tuple[float, ...] = ()
    if isinstance(rule, NoninferiorityRule | LearningRule) and rule.margin.kind == margin.kind:
        others = rule.sensitivity
    values = sorted({margin.value, *others})
    parts = []
    for v in values:
        p = _p(h, margin_contrast(margin.with_value(v), new, ref, na))
        mark = " (registered)" if v == margin.value else ""
        text = format_p(p)
        parts.append(f"{margin.kind} {v:g}: p {text if text[0] in '<>' else '= ' + text}{mark}")
    return f"margin sensitivity, {h.test}, uncorrected: " + "; ".join(parts)


def ni_test(
    h: HypothesisPlan,
    margin: Margin,
    new: np.ndarray,
    ref: np.ndarray,
    na: np.ndarray,
    names: tuple[str, str, str],
    phase: tuple[str, str],
    suffix: str = "",
) -> TestResult:
    """Non-inferiority of ``new`` to ``ref`` at ``margin`` (``names``: new, ref, No Assist).

    ``suffix`` tells a second margin's claim apart (e.g. ``" (ratio 1.5)"``).
    """
    n_new, n_ref, n_na = names
    test = contrast_test(
        margin_contrast(margin, new, ref, na),
        comparison=f"{h.dv}: {n_new} non-inferior to {n_ref} ({phase[0]}), {margin.describe()}",
        contrast=margin_formula(margin, n_new, n_ref, n_na),
        claim=f"{n_new} non-inferior to {n_ref}{suffix}",
        test=h.test,
        alpha=h.alpha,
        alternative="less" if h.sidedness == "one-sided" else "two-sided",
        sensitivity=sensitivity_line(h, margin, new, ref, na),
        margin_units=margin_units(margin, ref, na),
    )
    return replace(test, phase=phase[0], conditions=(n_new, n_ref), reference_phase=phase[1])


def below_test(
    h: HypothesisPlan,
    cond: np.ndarray,
    na: np.ndarray,
    names: tuple[str, str],
    phases: tuple[str, str],
    reduction: float = 0.0,
) -> TestResult:
    """``cond`` below ``1 - reduction`` times No Assist (``names``: condition, No Assist).

    With ``reduction`` 0 the claim is "less than No Assist"; above 0 it is the magnitude
    as a test, e.g. 0.2: ``cond - 0.8 na < 0``, "at least 20 % less".
    """
    factor = 1.0 - reduction
    if reduction > 0:
        formula = f"{names[0]} - {factor:g} {names[1]}"
        claim = f"{names[0]} needs at least {reduction:.0%} less {h.dv} than {names[1]}"
        what = f"at least {reduction:.0%} below"
    else:
        formula, claim = f"{names[0]} - {names[1]}", f"{names[0]} needs less {h.dv} than {names[1]}"
        what = "below"
    test = contrast_test(
        cond - factor * na,
        comparison=f"{h.dv}: {names[0]} ({phases[0]}) {what} {names[1]} ({phases[1]})",
        contrast=formula,
        claim=claim,
        test=h.test,
        alpha=h.alpha,
        alternative="less" if h.sidedness == "one-sided" else "two-sided",
    )
    # one round of a condition is not the condition: no mark on the figure's panel
    conditions = None if " round" in names[0] else (names[0], names[1])
    return replace(test, phase=phases[0], conditions=conditions, reference_phase=phases[1])


def other_p(test: TestResult) -> float:
    """The sensitivity test's p of a contrast test (the other one than the pre-specified)."""
    details = test.details
    if not isinstance(details, ContrastDetails):
        return test.p
    return details.wilcoxon_p if details.prespecified == "t" else details.t_p


def estimate(test: TestResult) -> float:
    """The estimate a decision test's claim is about: the mean contrast, else the CI's middle."""
    details = test.details
    if isinstance(details, ContrastDetails):
        return float(details.mean)
    if test.ci is not None:
        return 0.5 * (float(test.ci.low) + float(test.ci.high))
    return float("nan")


def claimed_side(test: TestResult) -> str:
    """``"below"`` or ``"above"``: which side of 0 the claim of ``test`` puts its estimate.

    A one-sided test claims its own side; a two-sided test of this package's rules claims
    "below" (lower effort is better) unless its contrast is a Likert score minus neutral.
    """
    if test.alternative == "greater":
        return "above"
    if test.alternative == "less":
        return "below"
    return "above" if test.comparison.startswith("Likert ") else "below"


def direction_checks(tests: Sequence[TestResult]) -> list[dict[str, Any]]:
    """One check per decision test: its estimate lies on the side of 0 its claim names.

    A two-sided test is significant wherever the effect points; a verdict counts a test
    only when the estimate points the claimed way, so "effort rises" never supports
    "effort falls". A non-finite estimate fails.
    """
    out = []
    for test in tests:
        value = estimate(test)
        side = claimed_side(test)
        met = math.isfinite(value) and (value < 0 if side == "below" else value > 0)
        out.append(
            {
                "criterion": f"direction of {test.comparison}: estimate {side} 0",
                "value": value,
                "required": 0.0,
                "met": bool(met),
                "reason": "a verdict is directional: the estimate must point the claimed way",
            }
        )
    return out


def decide(
    h: HypothesisPlan, tests: Sequence[TestResult], checks: Sequence[dict[str, Any]]
) -> tuple[list[TestResult], bool, bool]:
    """Correct the decision tests; whether the rule holds, and with the other test instead.

    The rule holds when every corrected p is below α, every check is met and every
    test's estimate points the way its claim says (:func:`direction_checks`).
    """
    corrected = holm(list(tests)) if h.correction == "holm" else list(tests)
    met = all(c["met"] for c in checks) and all(c["met"] for c in direction_checks(tests))
    holds = met and all(
        (t.p if t.p_corrected is None else t.p_corrected) < h.alpha for t in corrected
    )
    ps = np.array([other_p(t) for t in tests])
    if h.correction == "holm" and ps.size:
        ps = holm_adjusted(ps)
    other = met and bool(np.all(ps < h.alpha))
    return corrected, holds, other


def verdict_words(h: HypothesisPlan, holds: bool, other: bool) -> tuple[str, str]:
    """The verdict and the sentence on the sensitivity test."""
    verdict = "supported" if holds else "not supported"
    name = "Wilcoxon signed-rank" if h.other_test == "wilcoxon" else "t"
    agree = "the same verdict" if holds == other else f"{'supported' if other else 'not supported'}"
    return verdict, f"With the {name} tests instead (sensitivity): {agree}."
