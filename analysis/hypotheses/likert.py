"""The Likert survey: every scale above the neutral point; synthetic answers are not evidence."""

from __future__ import annotations

import math

import pandas as pd

from analysis.hypotheses.decision import decide, verdict_words
from analysis.hypotheses.spec import HypothesisError, HypothesisResult, guard
from analysis.hypotheses.wording import coefficient, verdicts
from analysis.plan import HypothesisPlan, LikertRule, decision_rule
from analysis.schema import SURVEY_COLUMNS
from analysis.stats import StatsError, contrast_test, cronbach_alpha, likert_differences

SURVEY_NEEDS: tuple[str, ...] = tuple(c for c in SURVEY_COLUMNS if c != "synthetic")
"""Columns of the survey table the Likert test needs (``synthetic`` optional)."""


def likert(survey: pd.DataFrame | None, h: HypothesisPlan, everyone: list[str]) -> HypothesisResult:
    """The Likert hypothesis of the plan on the survey table.

    Raises:
        HypothesisError: If the survey table lacks a column.
    """
    claim = decision_rule(h)
    if survey is None or survey.empty:
        reason = "no survey in this run"
        return HypothesisResult(
            h.name, claim, "not evaluable", [], f"{h.name} not evaluable: {reason}.", reason=reason
        )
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

    def run() -> HypothesisResult:
        wide = data.groupby(["participant", "scale"], sort=False)["value"].mean().unstack()
        complete = wide.dropna()
        n_all = len(set(everyone) | set(wide.index))
        if len(complete) < h.min_complete:
            raise_not_evaluable(len(complete), n_all, h.min_complete)
        tests, parts = [], []
        neutral = h.decided_by(LikertRule).neutral
        for scale in wide.columns:
            scores = complete[scale].to_numpy()
            tests.append(
                contrast_test(
                    likert_differences(scores, neutral),
                    comparison=f"Likert {scale} vs neutral {neutral:g}",
                    contrast=f"{scale} - {neutral:g}",
                    claim=f"{scale} above neutral",
                    test=h.test,
                    alpha=h.alpha,
                    alternative="greater" if h.sidedness == "one-sided" else "two-sided",
                )
            )
            items = data[data["scale"] == scale].pivot_table(
                index="participant", columns="item", values="value"
            )
            try:
                alpha, _ = cronbach_alpha(items)
            except StatsError:
                alpha = math.nan
            parts.append(
                f"{scale}: median {float(pd.Series(scores).median()):.2f}, "
                f"Cronbach's α = {coefficient(alpha)}"
            )
        tests, holds, other = decide(h, tests, [])
        verdict, sensitivity = verdict_words(h, holds, other)
        reason = ""
        if synthetic:
            reason = "synthetic answers (drawn by the simulated participants' responder)"
            summary_head = f"{h.name} not evidence: {reason}; the rule would read {verdict}."
            verdict = "not evidence"
        else:
            summary_head = f"{h.name} {verdict} ({len(tests)} scale(s), n = {len(complete)})."
        summary = f"{summary_head} {'; '.join(parts)}. {verdicts(tests)}. {sensitivity}"
        return HypothesisResult(h.name, claim, verdict, tests, summary, reason=reason)

    result = guard(h.name, claim, run)
    if synthetic and result.verdict == "not evaluable":
        reason = f"synthetic answers; and {result.reason}"
        return HypothesisResult(
            h.name, claim, "not evidence", [], f"{h.name} not evidence: {reason}.", reason=reason
        )
    return result


def raise_not_evaluable(n: int, n_all: int, need: int) -> None:
    """Raise the "too few complete participants" reason of the survey."""
    from analysis.hypotheses.spec import NotEvaluable

    raise NotEvaluable(f"{n} of {n_all} participants answered every scale, the plan needs {need}")
