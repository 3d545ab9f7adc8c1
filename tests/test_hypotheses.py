"""Tests of analysis.hypotheses on synthetic trial tables with a known truth."""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from analysis.hypotheses import (
    HypothesisError,
    HypothesisResult,
    HypothesisSpec,
    effort_table,
    evaluate,
)

# phase -> (tasks, conditions, trials per task), as in protocols/paper.yaml
PAPER = {
    "known_demos": (["notepad", "tape"], ["noassist"], 3),
    "known": (["notepad", "tape"], ["bayes", "sari"], 3),
    "learn": (["cup", "drawer"], ["sari", "noassist"], 9),
    "revisit": (["notepad", "tape"], ["noassist", "sari_task", "sari_all"], 3),
}

Truth = Callable[[str, str, int], float]


def good_truth(phase: str, condition: str, repetition: int) -> float:
    """sari ~ bayes < noassist, learning over the rounds, sari_all ~ sari_task."""
    if condition == "noassist":
        return 1.0
    if phase == "learn":
        return 0.95 - 0.05 * repetition
    return 0.6


def make_trials(
    truth: Truth = good_truth,
    *,
    seed: int = 0,
    n: int = 10,
    phases: dict[str, tuple[list[str], list[str], int]] | None = None,
    noise: float = 0.05,
) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        offset = rng.normal(0.0, 0.05)
        for phase, (tasks, conditions, k) in (phases or PAPER).items():
            trial = 0
            for condition in conditions:
                for task in tasks:
                    for repetition in range(k):
                        effort = truth(phase, condition, repetition) + offset
                        rows.append(
                            {
                                "participant": f"S{i + 1:02d}",
                                "phase": phase,
                                "task": task,
                                "condition": condition,
                                "repetition": repetition,
                                "trial": trial,
                                "model_round": repetition // 3 if condition != "noassist" else -1,
                                "success": float(rng.random() < 0.9),
                                "duration_s": 10.0,
                                "input_time_s": 5.0,
                                "effort": effort + rng.normal(0.0, noise),
                                "mean_beta": 0.5,
                                "final_error_m": 0.01,
                            }
                        )
                        trial += 1
    return pd.DataFrame(rows)


def make_survey(center: float = 5.5, *, seed: int = 0, synthetic: bool = True) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(10):
        trait = rng.normal(0.0, 0.8)
        for scale in ("recognize", "replicate", "prefer"):
            for item in range(3):
                value = np.clip(np.round(center + trait + rng.normal(0.0, 0.6)), 1, 7)
                rows.append(
                    {
                        "participant": f"S{i + 1:02d}",
                        "scale": scale,
                        "item": item,
                        "value": float(value),
                        "synthetic": synthetic,
                    }
                )
    return pd.DataFrame(rows)


def by_name(results: list[HypothesisResult]) -> dict[str, HypothesisResult]:
    return {r.hypothesis: r for r in results}


# ---------------------------------------------------------------------------------------------
# H1


def test_h1_is_supported_when_sari_matches_bayes_and_both_beat_noassist() -> None:
    h1 = by_name(evaluate(make_trials()))["H1"]
    assert h1.supported
    assert [t.test for t in h1.tests][0] == "TOST non-inferiority"
    assert all(t.p_corrected is not None and t.p_corrected < 0.05 for t in h1.tests)
    assert all(t.n == 10 for t in h1.tests)
    assert h1.summary.startswith("H1 supported (n = 10 participants)")
    assert "margin 0.1" in h1.claim


def test_h1_is_not_supported_when_sari_is_much_worse_than_bayes() -> None:
    def truth(phase: str, condition: str, repetition: int) -> float:
        return {"bayes": 0.5, "sari": 0.9}.get(condition, good_truth(phase, condition, repetition))

    h1 = by_name(evaluate(make_trials(truth)))["H1"]
    assert not h1.supported
    ni = h1.tests[0]
    assert ni.p > 0.5
    assert "not shown to be no worse" in ni.verdict
    assert h1.summary.startswith("H1 not supported")


def test_h1_tests_participant_means_with_noassist_from_the_demonstrations() -> None:
    trials = make_trials()
    h1 = by_name(evaluate(trials))["H1"]
    means = trials.groupby(["phase", "condition", "participant"])["effort"].mean()
    sari, noassist = means["known", "sari"], means["known_demos", "noassist"]
    test = h1.tests[1]
    assert test.comparison == "effort: sari (known) vs noassist (known_demos)"
    if test.test == "paired t-test":
        reference = sps.ttest_rel(sari, noassist, alternative="less")
    else:
        reference = sps.wilcoxon(sari, noassist, alternative="less")
    assert test.statistic == pytest.approx(reference.statistic, rel=1e-10)
    assert test.p == pytest.approx(reference.pvalue, rel=1e-10)


def test_the_margin_is_a_parameter() -> None:
    def truth(phase: str, condition: str, repetition: int) -> float:
        return {"bayes": 0.55, "sari": 0.7}.get(condition, good_truth(phase, condition, repetition))

    trials = make_trials(truth)
    assert not by_name(evaluate(trials))["H1"].supported  # 0.15 worse > margin 0.10
    wide = by_name(evaluate(trials, spec=HypothesisSpec(margin=0.3)))["H1"]
    assert wide.supported
    assert wide.tests[0].details.margin == 0.3


# ---------------------------------------------------------------------------------------------
# H2


def test_h2_is_supported_when_effort_falls_over_the_rounds() -> None:
    h2 = by_name(evaluate(make_trials()))["H2"]
    assert h2.supported
    omnibus, trend, first_last, final = h2.tests
    assert omnibus.test in ("repeated-measures ANOVA", "Friedman")
    assert trend.test == "linear mixed model" and trend.effect_size < 0
    assert trend.effect_size == pytest.approx(-0.05, abs=0.01)
    assert "round 3" in first_last.comparison and "round 1" in first_last.comparison
    assert final.comparison == "effort: sari round 3 vs noassist (learn)"
    assert "round 1 0.8" in h2.summary


def test_h2_is_not_supported_when_effort_stays_flat() -> None:
    def flat(phase: str, condition: str, repetition: int) -> float:
        return 1.0 if condition == "noassist" else 0.7

    h2 = by_name(evaluate(make_trials(flat, seed=1)))["H2"]
    assert not h2.supported
    _, trend, first_last, final = h2.tests
    assert trend.p_corrected is not None and trend.p_corrected >= 0.05
    assert first_last.p_corrected is not None and first_last.p_corrected >= 0.05
    assert final.p_corrected is not None and final.p_corrected < 0.05  # still below No Assist


def test_h2_is_not_supported_when_the_last_round_is_not_below_noassist() -> None:
    def slow(phase: str, condition: str, repetition: int) -> float:
        if phase == "learn" and condition == "sari":
            return 1.6 - 0.05 * repetition  # falls, but ends at 1.2 > 1.0
        return good_truth(phase, condition, repetition)

    h2 = by_name(evaluate(make_trials(slow)))["H2"]
    assert not h2.supported
    assert h2.tests[1].p_corrected is not None and h2.tests[1].p_corrected < 0.05


def test_h2_rounds_follow_the_repetitions() -> None:
    trials = make_trials()
    h2 = by_name(evaluate(trials))["H2"]
    sari = trials[(trials["phase"] == "learn") & (trials["condition"] == "sari")]
    last = sari[sari["repetition"] >= 6].groupby("participant")["effort"].mean()
    noassist = trials[(trials["phase"] == "learn") & (trials["condition"] == "noassist")]
    final = h2.tests[3]
    assert final.details.mean_a == pytest.approx(last.mean())
    assert final.details.mean_b == pytest.approx(
        noassist.groupby("participant")["effort"].mean().mean()
    )


# ---------------------------------------------------------------------------------------------
# H3


def test_h3_is_supported_when_sari_all_matches_sari_task() -> None:
    h3 = by_name(evaluate(make_trials()))["H3"]
    assert h3.supported
    assert h3.tests[0].comparison.startswith("effort: sari_all vs sari_task (revisit)")
    assert h3.tests[1].comparison == "effort: sari_all (revisit) vs noassist (revisit)"


def test_h3_is_not_supported_when_sari_all_is_worse_than_sari_task() -> None:
    def truth(phase: str, condition: str, repetition: int) -> float:
        return 0.9 if condition == "sari_all" else good_truth(phase, condition, repetition)

    h3 = by_name(evaluate(make_trials(truth)))["H3"]
    assert not h3.supported
    assert h3.tests[0].p > 0.05


# ---------------------------------------------------------------------------------------------
# Missing data


def test_a_missing_phase_gives_an_unsupported_hypothesis_with_a_message() -> None:
    trials = make_trials()
    results = by_name(evaluate(trials[trials["phase"] != "revisit"]))
    h3 = results["H3"]
    assert not h3.supported
    assert h3.tests == []
    assert "no phase 'revisit'" in h3.summary
    assert results["H1"].supported and results["H2"].supported


def test_a_missing_condition_is_named_in_the_summary() -> None:
    trials = make_trials()
    h1 = by_name(evaluate(trials[trials["condition"] != "bayes"]))["H1"]
    assert not h1.supported
    assert "no condition 'bayes' in phase 'known'" in h1.summary


def test_too_few_participants_give_an_unsupported_hypothesis() -> None:
    h1 = by_name(evaluate(make_trials(n=2)))["H1"]
    assert not h1.supported
    assert "need at least 3" in h1.summary


def test_nan_effort_rows_are_dropped_and_counted() -> None:
    trials = make_trials()
    trials.loc[trials.index[:2], "effort"] = np.nan  # two known_demos trials of S01
    s02_sari = (trials["participant"] == "S02") & (trials["phase"] == "known")
    s02_sari &= trials["condition"] == "sari"
    trials.loc[s02_sari, "effort"] = np.nan  # S02 has no sari effort at all
    h1 = by_name(evaluate(trials))["H1"]
    assert h1.tests[1].n == 9  # S02 dropped from sari vs noassist
    assert h1.tests[1].dropped.n == 1
    assert h1.tests[2].n == 10  # S01 kept with its remaining demonstrations
    assert "8 trial(s) without a recorded effort were dropped" in h1.summary


def test_a_trials_table_without_the_required_columns_is_refused() -> None:
    with pytest.raises(HypothesisError, match="missing column"):
        evaluate(make_trials().drop(columns=["repetition"]))


def test_a_differently_named_protocol_is_evaluated_through_the_spec() -> None:
    phases = {
        "demo": (["a"], ["manual"], 3),
        "pair": (["a"], ["goal", "ours"], 3),
        "new": (["b"], ["ours", "manual"], 9),
        "back": (["a"], ["manual", "ours_t", "ours_a"], 3),
    }
    rename = {"manual": "noassist", "goal": "bayes", "ours": "sari"}
    rename |= {"ours_t": "sari_task", "ours_a": "sari_all"}
    phase_of = {"demo": "known_demos", "pair": "known", "new": "learn", "back": "revisit"}

    def truth(phase: str, condition: str, repetition: int) -> float:
        return good_truth(phase_of[phase], rename[condition], repetition)

    spec = HypothesisSpec(
        demos_phase="demo",
        known_phase="pair",
        learn_phase="new",
        revisit_phase="back",
        noassist="manual",
        bayes="goal",
        sari="ours",
        sari_task="ours_t",
        sari_all="ours_a",
    )
    results = evaluate(make_trials(truth, phases=phases), spec=spec)
    assert [r.supported for r in results[:3]] == [True, True, True]
    assert not evaluate(make_trials(truth, phases=phases))[0].supported


def test_a_bad_spec_is_refused() -> None:
    with pytest.raises(HypothesisError, match="margin must be positive"):
        HypothesisSpec(margin=-0.1)


# ---------------------------------------------------------------------------------------------
# Likert


def test_likert_scales_above_neutral_are_supported_but_flagged_synthetic() -> None:
    likert = by_name(evaluate(make_trials(), make_survey(5.5)))["Likert"]
    assert likert.supported
    assert [t.comparison for t in likert.tests] == [
        "Likert recognize vs neutral 4",
        "Likert replicate vs neutral 4",
        "Likert prefer vs neutral 4",
    ]
    assert likert.summary.startswith("Synthetic answers: not evidence.")
    assert all(t.details.synthetic is True for t in likert.tests)
    assert all(t.extra()["note"] == "synthetic answers: not evidence" for t in likert.tests)


def test_likert_uses_participant_scale_means_and_cronbach_alpha_per_scale() -> None:
    survey = make_survey(5.5, synthetic=False)
    likert = by_name(evaluate(make_trials(), survey))["Likert"]
    scale = survey[survey["scale"] == "prefer"]
    scores = scale.groupby("participant")["value"].mean()
    wide = scale.pivot(index="participant", columns="item", values="value").to_numpy()
    k = wide.shape[1]
    alpha = k / (k - 1) * (1 - wide.var(axis=0, ddof=1).sum() / wide.sum(axis=1).var(ddof=1))
    test = likert.tests[2]
    assert test.p == pytest.approx(sps.wilcoxon(scores - 4.0).pvalue, rel=1e-10)
    assert test.details.reliability.alpha == pytest.approx(alpha, rel=1e-10)
    assert not likert.summary.startswith("Synthetic")


def test_likert_near_neutral_is_not_supported_and_no_survey_is_reported() -> None:
    assert not by_name(evaluate(make_trials(), make_survey(4.0)))["Likert"].supported
    missing = by_name(evaluate(make_trials()))["Likert"]
    assert not missing.supported
    assert "no survey" in missing.summary


# ---------------------------------------------------------------------------------------------
# Tables and serialization


def test_effort_table_summarizes_participant_means() -> None:
    trials = pd.DataFrame(
        {
            "participant": ["S1", "S1", "S2", "S2", "S3", "S1"],
            "phase": ["p"] * 5 + ["q"],
            "condition": ["c"] * 5 + ["d"],
            "effort": [1.0, 3.0, 4.0, np.nan, 6.0, 0.5],
            "success": [1.0, 0.0, 1.0, 1.0, 1.0, 1.0],
        }
    )
    table = effort_table(trials)
    assert table[["phase", "condition"]].values.tolist() == [["p", "c"], ["q", "d"]]
    row = table.iloc[0]
    assert row["n"] == 3 and row["n_trials"] == 5 and row["n_missing"] == 1
    assert row["mean"] == pytest.approx(4.0)  # participant means 2, 4, 6
    assert row["sd"] == pytest.approx(2.0)
    assert row["median"] == pytest.approx(4.0)
    assert row["success_rate"] == pytest.approx(0.8)
    assert np.isnan(table.iloc[1]["sd"])


def test_results_serialize_to_json() -> None:
    results = evaluate(make_trials(), make_survey())
    data = [r.to_dict() for r in results]
    json.dumps(data, allow_nan=False)
    assert [d["hypothesis"] for d in data] == ["H1", "H2", "H3", "Likert"]
    assert set(data[0]) == {"hypothesis", "supported", "claim", "summary", "tests"}
    assert data[0]["tests"][0]["test"] == "TOST non-inferiority"
