"""The Likert survey: every scale above the neutral point."""

from __future__ import annotations

import math
from dataclasses import replace

import pandas as pd

from analysis.hypotheses.spec import HypothesisError, HypothesisResult, HypothesisSpec, significant
from analysis.hypotheses.wording import coefficient, decision
from analysis.schema import SURVEY_COLUMNS
from analysis.stats import (
    Interval,
    OneSampleDetails,
    Reliability,
    StatsError,
    TestResult,
    cronbach_alpha,
    holm,
    one_sample_wilcoxon,
)

SURVEY_NEEDS: tuple[str, ...] = tuple(c for c in SURVEY_COLUMNS if c != "synthetic")
"""Columns of the survey table the Likert test needs (``synthetic`` optional)."""


def _details(test: TestResult) -> OneSampleDetails:
    assert isinstance(test.details, OneSampleDetails)
    return test.details


def _reliability(test: TestResult) -> Reliability:
    reliability = _details(test).reliability
    assert reliability is not None
    return reliability


def likert(survey: pd.DataFrame | None, spec: HypothesisSpec) -> HypothesisResult:
    """The Likert hypothesis on the survey table (not supported without a survey)."""
    claim = (
        f"Every survey scale (participant mean of its items) lies above the neutral "
        f"{spec.neutral:g}; supported iff each scale's two-sided one-sample Wilcoxon test is "
        f"significant at {spec.alpha:g} after Holm correction across scales, in the "
        "positive direction."
    )
    if survey is None or survey.empty:
        return HypothesisResult("Likert", claim, False, [], "Not tested: no survey in this run.")
    missing = [c for c in SURVEY_NEEDS if c not in survey.columns]
    if missing:
        raise HypothesisError(f"survey table: missing column(s) {', '.join(missing)}")
    data = survey.assign(
        participant=survey["participant"].astype(str),
        value=pd.to_numeric(survey["value"], errors="coerce").astype(float),
    )
    synthetic = "synthetic" in data and bool(
        data["synthetic"].astype("boolean").fillna(False).any()
    )
    tests, untested = [], []
    for scale, items in data.groupby("scale", sort=False):
        scores = items.groupby("participant")["value"].mean()
        try:
            test = one_sample_wilcoxon(
                scores.to_numpy(),
                mu=spec.neutral,
                comparison=f"Likert {scale} vs neutral {spec.neutral:g}",
                alpha=spec.alpha,
                label=f"{scale} ratings",
            )
        except StatsError as err:
            untested.append(f"{scale} ({err})")
            continue
        wide = items.pivot_table(index="participant", columns="item", values="value")
        try:
            alpha, (low, high) = cronbach_alpha(wide)
        except StatsError:
            alpha, low, high = math.nan, math.nan, math.nan
        reliability = Reliability(alpha, Interval(low, high, 0.95), int(wide.shape[1]))
        details = replace(_details(test), reliability=reliability, synthetic=synthetic)
        tests.append(replace(test, details=details))
    tests = holm(tests)
    supported = bool(tests) and not untested
    supported = supported and all(
        significant(t, spec.alpha) and _details(t).median > spec.neutral for t in tests
    )
    parts = [
        f"{t.comparison.split(' vs ')[0].removeprefix('Likert ')}: median "
        f"{_details(t).median:.2f}, {t.report}, "
        f"Cronbach's α = {coefficient(_reliability(t).alpha)}"
        for t in tests
    ]
    summary = (
        ("Synthetic answers: not evidence. " if synthetic else "")
        + f"Likert {decision(supported)} ({len(tests)} scale(s)). "
        + "; ".join(parts)
        + "."
        + (f" Not tested: {'; '.join(untested)}." if untested else "")
    )
    return HypothesisResult("Likert", claim, supported, tests, summary)
