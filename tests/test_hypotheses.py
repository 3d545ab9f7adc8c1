"""Tests of analysis.hypotheses: the plan's decision rules on tables with a known truth."""

from __future__ import annotations

import json
from dataclasses import fields, replace

import numpy as np
import pandas as pd
import pytest
from statsmodels.stats.multitest import multipletests
from support.study_tables import good_truth, make_survey, make_trials

from analysis.hypotheses import VERDICTS, HypothesisError, HypothesisResult, evaluate
from analysis.hypotheses.decision import holm_adjusted, margin_contrast
from analysis.plan import AnalysisPlan, HypothesisPlan, Margin, default_plan
from analysis.stats import ContrastDetails, ConvergenceError, mixed_model_trend


def by_name(results: list[HypothesisResult]) -> dict[str, HypothesisResult]:
    return {r.hypothesis: r for r in results}


def with_cells(cells: dict[tuple[str, str], float]):
    """good_truth with some (phase, condition) cells replaced."""

    def truth(phase: str, condition: str, repetition: int) -> float:
        if (phase, condition) in cells:
            return cells[(phase, condition)]
        return good_truth(phase, condition, repetition)

    return truth


def plan_with(name: str, **changes: object) -> AnalysisPlan:
    """The default plan with fields of hypothesis ``name`` or of its decision rule changed."""
    plan = default_plan()

    def changed(h: HypothesisPlan) -> HypothesisPlan:
        own = {f.name for f in fields(h)}
        rule = replace(h.decision, **{k: v for k, v in changes.items() if k not in own})
        return replace(h, decision=rule, **{k: v for k, v in changes.items() if k in own})

    return AnalysisPlan(tuple(changed(h) if h.name == name else h for h in plan.hypotheses))


def test_the_good_truth_supports_every_hypothesis_and_supported_matches_the_verdict() -> None:
    results = by_name(evaluate(make_trials(), make_survey(synthetic=False)))
    for name in ("H1", "H2", "H3", "Likert"):
        assert results[name].verdict == "supported", results[name].summary
        assert results[name].supported is True
        assert results[name].to_dict()["verdict"] == "supported"


def test_h3_with_fifty_percent_more_effort_is_not_supported_at_the_default_margin() -> None:
    """Why: Ours (all) 0.255 vs Ours (task) 0.17 read "supported" at the old 0.1 margin."""
    cells = {
        ("revisit", "sari_task"): 0.17,
        ("revisit", "sari_all"): 0.255,
        ("revisit", "noassist"): 0.84,
    }
    trials = make_trials(with_cells(cells), noise=0.02)
    h3 = by_name(evaluate(trials))["H3"]
    assert h3.verdict == "not supported"
    ni = h3.tests[0]
    assert isinstance(ni.details, ContrastDetails)
    assert ni.details.mean > 0  # 0.255 - 1.2 * 0.17 = +0.051: outside the margin
    assert "registered" in ni.details.sensitivity
    # the margin decides: a deviating plan allowing twice the effort supports it
    wide = plan_with("H3", margin=Margin("ratio", 2.0, "a deliberately wide margin"))
    assert by_name(evaluate(trials, plan=wide))["H3"].verdict == "supported"


def test_each_margin_is_reported_at_values_of_its_own_kind() -> None:
    """Why: H1's ratio margin was tested at its share values 0.1, 0.3, 0.5 read as ratios."""
    h1 = by_name(evaluate(make_trials()))["H1"]
    lines = {
        t.comparison: t.details.sensitivity
        for t in h1.tests
        if isinstance(t.details, ContrastDetails) and t.details.sensitivity
    }
    (share,) = [line for claim, line in lines.items() if "(ratio" not in claim]
    (ratio,) = [line for claim, line in lines.items() if "(ratio" in claim]
    values = [part.split(":")[0] for part in share.split("uncorrected: ", 1)[1].split("; ")]
    assert values == ["share 0.1", "share 0.2", "share 0.3", "share 0.5"]
    assert "share" not in ratio and "ratio 1.5: p" in ratio and "registered" in ratio
    assert "ratio 0.1" not in ratio


def test_h1_with_ours_keeping_little_of_bayes_benefit_is_not_supported() -> None:
    """Why: Ours 0.73 vs Bayes 0.65 vs No Assist 0.84 read "supported"."""
    cells = {("known", "sari"): 0.73, ("known", "bayes"): 0.65, ("known_demos", "noassist"): 0.84}
    h1 = by_name(evaluate(make_trials(with_cells(cells), noise=0.02)))["H1"]
    assert h1.verdict == "not supported"
    assert "non-inferior to bayes: not shown" in h1.summary


def test_h2_with_rounds_090_085_080_against_noassist_084_is_not_supported() -> None:
    def truth(phase: str, condition: str, repetition: int) -> float:
        if phase == "learn":
            return 0.84 if condition == "noassist" else (0.90, 0.85, 0.80)[repetition // 3]
        return good_truth(phase, condition, repetition)

    h2 = by_name(evaluate(make_trials(truth, noise=0.01)))["H2"]
    assert h2.verdict == "not supported"
    # the magnitude is a test: round 3 - 0.8 No Assist < 0, here 0.80 - 0.672 > 0
    (magnitude,) = [t for t in h2.tests if "at least 20% below" in t.comparison]
    assert magnitude.details.mean == pytest.approx(0.80 - 0.8 * 0.84, abs=0.02)
    assert "not shown" in magnitude.verdict


def test_h2_with_a_costly_first_encounter_is_not_supported() -> None:
    """Why: with the agreement gate off round 1 cost 1.49 against No Assist's 0.87."""

    def truth(phase: str, condition: str, repetition: int) -> float:
        if phase == "learn":
            return 0.87 if condition == "noassist" else (1.49, 0.5, 0.3)[repetition // 3]
        return good_truth(phase, condition, repetition)

    h2 = by_name(evaluate(make_trials(truth)))["H2"]
    assert h2.verdict == "not supported"
    for task in ("cup", "drawer"):  # an intersection: each new task's round 1 on its own
        assert f"round 1 of {task} non-inferior to noassist: not shown" in h2.summary


def test_h1_on_3_of_10_participants_is_not_evaluable_and_says_who_is_missing() -> None:
    trials = make_trials()
    lost = trials["participant"].isin([f"S{i:02d}" for i in range(4, 11)])
    trials = trials[~(lost & (trials["phase"] == "known") & (trials["condition"] == "bayes"))]
    h1 = by_name(evaluate(trials))["H1"]
    assert h1.verdict == "not evaluable"
    assert h1.supported is False
    assert "3 of 10 participants complete, the plan needs 8" in h1.reason
    assert "S04 (bayes in known)" in h1.reason


def test_the_demo_with_two_participants_reads_not_evaluable() -> None:
    results = by_name(
        evaluate(
            make_trials(n=2), make_survey(synthetic=False).query("participant in ['S01', 'S02']")
        )
    )
    assert {r.verdict for r in results.values()} == {"not evaluable"}


def test_synthetic_likert_answers_are_not_evidence_however_high() -> None:
    likert = by_name(evaluate(make_trials(), make_survey(6.5, synthetic=True)))["Likert"]
    assert likert.verdict == "not evidence"
    assert likert.supported is False
    assert "synthetic" in likert.reason
    assert "the rule would read supported" in likert.summary


def test_likert_near_neutral_is_not_supported_and_no_survey_is_not_evaluable() -> None:
    near = by_name(evaluate(make_trials(), make_survey(4.0, synthetic=False)))["Likert"]
    assert near.verdict == "not supported"
    assert by_name(evaluate(make_trials()))["Likert"].verdict == "not evaluable"


def test_a_random_slope_model_that_fails_makes_h2_not_evaluable(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import analysis.stats.trend as trend

    class Broken:
        def __init__(self, *args: object, **kwargs: object) -> None:
            pass

        def fit(self, **kwargs: object) -> None:
            raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setattr(trend.smf, "mixedlm", Broken)
    plan = plan_with("H2", trend="random_slope")
    h2 = by_name(evaluate(make_trials(), plan=plan))["H2"]
    assert h2.verdict == "not evaluable"
    assert "did not converge" in h2.reason and "LinAlgError" in h2.reason
    frame = make_trials().query("phase == 'learn' and condition == 'sari'")
    with pytest.raises(ConvergenceError, match="LinAlgError"):
        mixed_model_trend(frame, "effort", "repetition", "participant", comparison="c")


def test_the_prespecified_test_decides_and_the_other_is_the_sensitivity() -> None:
    t_plan = evaluate(make_trials())
    w_plan = evaluate(make_trials(), plan=plan_with("H1", test="wilcoxon"))
    assert t_plan[0].tests[0].test == "one-sample t-test"
    assert w_plan[0].tests[0].test == "Wilcoxon signed-rank"
    assert "With the Wilcoxon signed-rank tests instead (sensitivity)" in t_plan[0].summary
    assert t_plan[0].tests[0].to_dict()["extra"]["sensitivity_test"] == "Wilcoxon signed-rank"


def test_h2_reports_the_rm_anova_with_greenhouse_geisser_always_applied() -> None:
    h2 = by_name(evaluate(make_trials()))["H2"]
    anova = [t for t in h2.sensitivity if t.test == "repeated-measures ANOVA"]
    assert anova and anova[0].to_dict()["extra"]["gg_applied"] is True


def test_the_share_margin_contrast_is_the_benefit_kept() -> None:
    new, ref, na = np.array([0.7]), np.array([0.6]), np.array([1.0])
    # keeps (1 - 0.7) / (1 - 0.6) = 75 % of the benefit: inside a 30 % share, outside 20 %
    assert margin_contrast(Margin("share", 0.3, "r"), new, ref, na)[0] < 0
    assert margin_contrast(Margin("share", 0.2, "r"), new, ref, na)[0] > 0
    assert margin_contrast(Margin("ratio", 1.2, "r"), new, ref, na)[0] == pytest.approx(-0.02)
    assert margin_contrast(Margin("absolute", 0.05, "r"), new, ref, na)[0] == pytest.approx(0.05)


def test_holm_adjusted_matches_statsmodels() -> None:
    p = np.random.default_rng(3).uniform(0, 0.2, size=(20, 4))
    expected = np.array([multipletests(row, method="holm")[1] for row in p])
    np.testing.assert_allclose(holm_adjusted(p), expected, rtol=1e-12)


def test_a_missing_phase_is_not_evaluable_and_named() -> None:
    trials = make_trials()
    h3 = by_name(evaluate(trials[trials["phase"] != "revisit"]))["H3"]
    assert h3.verdict == "not evaluable"
    assert "no phase 'revisit'" in h3.reason


def test_a_trials_table_without_the_required_columns_is_refused() -> None:
    with pytest.raises(HypothesisError, match="repetition"):
        evaluate(make_trials().drop(columns="repetition"))


def test_an_unknown_verdict_is_refused() -> None:
    with pytest.raises(HypothesisError, match="unknown verdict"):
        HypothesisResult("H1", "claim", "probably")
    assert VERDICTS == ("supported", "not supported", "not evaluable", "not evidence")


def test_results_serialize_to_json_with_verdicts() -> None:
    results = evaluate(make_trials(), make_survey())
    text = json.dumps([r.to_dict() for r in results], allow_nan=True)
    loaded = json.loads(text)
    assert [r["verdict"] for r in loaded] == [r.verdict for r in results]
    assert all(r["supported"] == (r["verdict"] == "supported") for r in loaded)


def test_effort_table_summarizes_participant_means() -> None:
    from analysis.hypotheses import effort_table

    table = effort_table(make_trials())
    row = table[(table["phase"] == "known") & (table["condition"] == "sari")].iloc[0]
    assert row["n"] == 10 and row["mean"] == pytest.approx(0.6, abs=0.05)
    assert isinstance(table, pd.DataFrame)
