"""Tables built to break the verdicts: each must read not supported, not evaluable or refused.

Every table is of the paper's design (10 participants, support/study_tables.py); the truth
in each is one a reviewer would call a bad assistant, and the old rules called "supported".
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from support.study_tables import good_truth, make_survey, make_trials

from analysis.hypotheses import HypothesisError, HypothesisResult, evaluate
from analysis.hypotheses.design import Design
from analysis.plan import AnalysisPlan, default_plan


def by_name(results: list[HypothesisResult]) -> dict[str, HypothesisResult]:
    return {r.hypothesis: r for r in results}


def two_sided() -> AnalysisPlan:
    plan = default_plan()
    return AnalysisPlan(tuple(replace(h, sidedness="two-sided") for h in plan.hypotheses))


def test_every_assistant_at_1_6_times_no_assist_supports_nothing_even_two_sided() -> None:
    def truth(phase: str, condition: str, repetition: int) -> float:
        return 1.0 if condition == "noassist" else 1.6

    trials = make_trials(truth, noise=0.05)
    for plan in (default_plan(), two_sided()):
        results = by_name(evaluate(trials, plan=plan))
        for name in ("H1", "H3"):
            assert results[name].verdict == "not supported", results[name].summary
            # the estimate of the below-No-Assist contrast points the wrong way and says so
            new = {"H1": "sari", "H3": "sari_all"}[name]
            (below,) = [
                t for t in results[name].tests if t.comparison.startswith(f"effort: {new} (")
            ]
            assert below.details.mean > 0.5
            assert f"estimate {below.details.mean:.3f}" in results[name].summary
            wrong_way = [c for c in results[name].checks if c["criterion"].startswith("direction")]
            assert any(not c["met"] for c in wrong_way)


def test_h2_with_effort_rising_045_to_075_is_not_supported_two_sided() -> None:
    def truth(phase: str, condition: str, repetition: int) -> float:
        if phase == "learn" and condition == "sari":
            return 0.45 + 0.0375 * repetition
        return good_truth(phase, condition, repetition)

    trials = make_trials(truth, noise=0.02)
    h2 = by_name(evaluate(trials, plan=two_sided()))["H2"]
    assert h2.verdict == "not supported", h2.summary
    (slope,) = [t for t in h2.tests if "slopes" in t.comparison]
    assert slope.p < 0.025  # significant: two-sided, it would have counted before
    assert slope.details.mean > 0  # but the effort rises


def test_likert_answers_all_1_or_2_are_not_supported_two_sided() -> None:
    survey = make_survey(center=1.4, synthetic=False)
    survey["value"] = np.clip(survey["value"], 1, 2)
    likert = by_name(evaluate(make_trials(), survey, plan=two_sided()))["Likert"]
    assert likert.verdict == "not supported", likert.summary
    assert all(t.details.mean < 0 for t in likert.tests)


def test_the_verdict_line_carries_each_claims_estimate_and_ci() -> None:
    h1 = by_name(evaluate(make_trials()))["H1"]
    for test in h1.tests:
        ci = test.ci
        assert f"CI [{ci.low:.3f}, {ci.high:.3f}]" in h1.summary
        assert f"estimate {test.details.mean:.3f}" in h1.summary


def test_the_good_truth_still_supports_under_a_two_sided_plan() -> None:
    """The direction rule removes only wrong-way support: the right way still passes."""
    results = by_name(evaluate(make_trials(), make_survey(synthetic=False), plan=two_sided()))
    for name in ("H1", "H2", "H3", "Likert"):
        assert results[name].verdict == "supported", results[name].summary


PAPER_DESIGN = Design(
    10,
    {
        "known_demos": ("notepad", "tape"),
        "known": ("notepad", "tape"),
        "learn": ("cup", "drawer"),
        "revisit": ("notepad", "tape"),
    },
    {"known_demos": 3, "known": 3, "learn": 9, "revisit": 3},
)


def test_keeping_each_participants_best_1_of_6_trials_is_not_evaluable() -> None:
    """Why: cherry-picking Ours' best trial turned p = .997 into p = .014, "10 complete of 10"."""

    def truth(phase: str, condition: str, repetition: int) -> float:
        if phase == "known":
            return 0.75 if condition == "sari" else 0.6
        return good_truth(phase, condition, repetition)

    trials = make_trials(truth, noise=0.15)
    ours = (trials["phase"] == "known") & (trials["condition"] == "sari")
    best = trials[ours].groupby("participant")["effort"].idxmin()
    picked = trials[~ours | trials.index.isin(best)]
    h1 = by_name(evaluate(picked, plan=default_plan(), design=PAPER_DESIGN))["H1"]
    assert h1.verdict == "not evaluable", h1.summary
    assert "0 of 10 participants complete" in h1.reason
    # the same table without the design counts one trial a cell as complete: the old hole
    assert by_name(evaluate(picked))["H1"].verdict != "not evaluable"


def test_two_absent_participants_read_8_of_10_planned_not_8_of_8() -> None:
    trials = make_trials(n=8)
    h1 = by_name(evaluate(trials, design=PAPER_DESIGN))["H1"]
    assert "8 complete of 10 planned participants" in h1.summary
    # three absent: fewer than the plan's 8 complete, and the message counts the absent
    h1 = by_name(evaluate(make_trials(n=7), design=PAPER_DESIGN))["H1"]
    assert h1.verdict == "not evaluable"
    assert "7 of 10 participants complete" in h1.reason
    assert "3 planned participant(s) not recorded" in h1.reason


def test_ours_failing_every_trial_does_not_support_h1_or_h3() -> None:
    trials = make_trials()
    ours = trials["condition"].isin(["sari", "sari_all"]) & trials["phase"].isin(
        ["known", "revisit"]
    )
    trials.loc[ours, "success"] = 0.0
    results = by_name(evaluate(trials))
    for name in ("H1", "H3"):
        assert results[name].verdict == "not supported", results[name].summary
        (success,) = [c for c in results[name].checks if c["criterion"].startswith("success")]
        assert success["met"] is False
    # the same effort with every trial successful is supported: success decided it
    trials.loc[:, "success"] = 1.0
    assert by_name(evaluate(trials))["H1"].verdict == "supported"


def test_the_success_bound_is_newcombes_hybrid_score_interval() -> None:
    """Oracle: Newcombe (1998) method 10, his example 56/70 vs 48/80: [0.0524, 0.3339]."""
    from analysis.hypotheses.success import newcombe_lower

    assert newcombe_lower(56, 70, 48, 80, 0.95) == pytest.approx(0.0524, abs=5e-5)
    # and the upper bound is the lower bound of the swapped difference
    assert -newcombe_lower(48, 80, 56, 70, 0.95) == pytest.approx(0.3339, abs=5e-5)


@pytest.mark.parametrize("bad", [-0.1, np.inf, -np.inf])
def test_negative_or_infinite_effort_is_refused(bad: float) -> None:
    trials = make_trials()
    trials.loc[5, "effort"] = bad
    with pytest.raises(HypothesisError, match="negative or infinite effort"):
        evaluate(trials)


def test_h2_round_1_harm_is_an_intersection_over_the_new_tasks() -> None:
    """Why: 1.7x No Assist on cup and 0.6x on drawer pooled to "no harm"."""

    def truth_of(trials: pd.DataFrame) -> pd.DataFrame:
        learn = (trials["phase"] == "learn") & (trials["condition"] == "sari")
        first = learn & (trials["repetition"] < 3)
        na = trials[(trials["phase"] == "learn") & (trials["condition"] == "noassist")]
        base = float(na["effort"].mean())
        out = trials.copy()
        out.loc[first & (out["task"] == "cup"), "effort"] = 1.7 * base
        out.loc[first & (out["task"] == "drawer"), "effort"] = 0.6 * base
        out.loc[learn & ~first, "effort"] = 0.5 * base
        return out

    trials = truth_of(make_trials())
    rng = np.random.default_rng(3)
    trials["effort"] = trials["effort"] + rng.normal(0.0, 0.02, len(trials))
    h2 = by_name(evaluate(trials))["H2"]
    assert h2.verdict == "not supported", h2.summary
    assert "round 1 of cup non-inferior to noassist: not shown" in h2.summary
    assert "round 1 of drawer non-inferior to noassist: shown" in h2.summary
    # pooled, round 1 is 1.15x No Assist: within the 1.2 margin's point estimate
    first = trials[(trials["phase"] == "learn") & (trials["repetition"] < 3)]
    assert first[first["condition"] == "sari"]["effort"].mean() < 1.2 * (
        trials[(trials["phase"] == "learn") & (trials["condition"] == "noassist")]["effort"].mean()
    )


def test_h2_rounds_come_from_the_recorded_model_round() -> None:
    """A model that was retrained every 2 repetitions does not fit rounds of 3."""
    trials = make_trials()
    learn = (trials["phase"] == "learn") & (trials["condition"] == "sari")
    trials.loc[learn, "model_round"] = trials.loc[learn, "repetition"] // 2
    h2 = by_name(evaluate(trials))["H2"]
    assert h2.verdict == "not evaluable"
    assert "retrain_every disagree" in h2.reason


def test_h1_cannot_pass_at_2_6_times_bayess_effort() -> None:
    """Why: Ours 0.245 vs Bayes 0.093 (No Assist 0.84) kept 80 % of Bayes' benefit."""

    def truth(phase: str, condition: str, repetition: int) -> float:
        cells = {"sari": 0.22, "bayes": 0.085, "noassist": 0.84}  # 2.6x Bayes
        return cells[condition] if phase in ("known", "known_demos") else 0.6

    trials = make_trials(truth, noise=0.005)
    trials["effort"] = trials["effort"].abs()
    h1 = by_name(evaluate(trials))["H1"]
    assert h1.verdict == "not supported", h1.summary
    share, ratio = h1.tests[0], h1.tests[1]
    assert "shown" in share.verdict and "not shown" not in share.verdict  # the share passes
    assert "not shown" in ratio.verdict  # the ratio to Bayes does not
