"""The modeled survey responder: its features by hand, its invariants, and a known truth."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.hypotheses.likert import likert
from analysis.plan import default_plan
from analysis.stats import DegenerateDataError, TestResult, contrast_test, likert_differences
from study.errors import StudyError
from study.trial.responder_config import EXPERIENCE_SCALES, ResponderConfig
from study.trial.survey import (
    Experience,
    experience_answers,
    experience_of,
    ordinal,
    synthetic_answers,
)

SCALES = dict.fromkeys(EXPERIENCE_SCALES, 3)
MODEL = ResponderConfig(model="experience")
LIKERT = next(h for h in default_plan().hypotheses if h.rule == "likert")


def _signed_rank(
    scores: object, mu: float, alternative: str = "two-sided", alpha: float = 0.05
) -> TestResult:
    """The plan's Likert test: a signed-rank test of the scores' differences from ``mu``."""
    return contrast_test(
        likert_differences(scores, mu),
        comparison="scores",
        contrast=f"score - {mu:g}",
        claim="the scores differ from neutral",
        test="wilcoxon",
        alpha=alpha,
        alternative=alternative,  # type: ignore[arg-type]
    )


def _trial(p, k, task, condition, input_s, duration_s, *, round_=-1, conflict=0.0, phase=None):
    return {
        "p": p,
        "trial": k,
        "phase": phase or f"phase{p}",
        "task": task,
        "condition": condition,
        "model_round": round_,
        "input_time_s": input_s,
        "duration_s": duration_s,
        "conflict_fraction": conflict,
        "success": True,
    }


def _participant(helped_effort: float, rng: np.random.Generator, *, spread: float = 0.05):
    """Demos of a known task, then a new task met first with help on two rounds, then alone.

    No Assist: input 9 s of 10 s (effort 0.9 against the 10 s reference); helped trials
    need ``helped_effort`` times the reference on average, 0.3 less on the second round
    than on the first (improvement).
    """
    rows = [_trial(0, k, "notepad", "noassist", 9.0, 10.0) for k in range(2)]
    for k in range(4):
        e = helped_effort + 0.15 - 0.3 * (k // 2) + rng.normal(0.0, spread)
        rows.append(_trial(1, k, "notepad", "sari", 10.0 * e, 10.0, round_=0 + k // 2))
    for k in range(4):
        e = helped_effort + 0.15 - 0.3 * (k // 2) + rng.normal(0.0, spread)
        rows.append(_trial(2, k, "cup", "sari", 10.0 * e, 10.0, round_=2 + k // 2))
    rows += [_trial(2, 4 + k, "cup", "noassist", 9.0, 10.0) for k in range(2)]
    return rows


def test_the_features_match_a_hand_computed_participant() -> None:
    rows = [
        _trial(0, 0, "notepad", "noassist", 9.0, 10.0),
        _trial(0, 1, "notepad", "noassist", 9.0, 10.0),  # reference 10 s, effort 0.9
        _trial(1, 0, "notepad", "sari", 5.0, 12.0, round_=0, conflict=0.2),  # effort 0.5
        _trial(1, 1, "notepad", "sari", 3.0, 12.0, round_=1, conflict=0.0),  # effort 0.3
        _trial(2, 0, "cup", "sari", 8.0, 10.0, round_=2, conflict=0.1),  # first met with help
        _trial(2, 1, "cup", "noassist", 7.0, 10.0),  # cup reference 10 s, effort 0.7
    ]
    felt = experience_of(pd.DataFrame(rows).sample(frac=1.0, random_state=1))  # any row order
    # No Assist efforts 0.9, 0.9, 0.7; helped 0.5, 0.3, 0.8
    assert felt.benefit == pytest.approx((0.9 + 0.9 + 0.7) / 3 - (0.5 + 0.3 + 0.8) / 3)
    assert felt.conflict == pytest.approx(0.1)
    # durations / reference: No Assist 1, 1, 1; helped 1.2, 1.2, 1.0
    assert felt.slowdown == pytest.approx((1.2 + 1.2 + 1.0) / 3 - 1.0)
    # notepad's first trial was No Assist; cup's first (round 2) cost 0.8 against 0.7 alone
    assert felt.first_benefit == pytest.approx(0.7 - 0.8)
    # notepad under sari: 0.5 on its first round, 0.3 on its second
    assert felt.improvement == pytest.approx(0.2)


def test_no_help_at_all_is_no_experience() -> None:
    rows = [_trial(0, k, "notepad", "noassist", 9.0, 10.0) for k in range(3)]
    assert experience_of(rows) == Experience()
    assert experience_of([]) == Experience()


def test_the_latent_scores_follow_the_documented_mapping() -> None:
    felt = Experience(benefit=0.5, first_benefit=-0.1, conflict=0.2, slowdown=0.3, improvement=0.4)
    g = ResponderConfig(
        model="experience", effort_gain=2.0, conflict_gain=3.0, wait_gain=5.0, improve_gain=7.0
    )
    assert felt.latent("recognize", g) == pytest.approx(1.0 - 0.6)
    assert felt.latent("replicate", g) == pytest.approx(1.0 - 1.5)
    assert felt.latent("return", g) == pytest.approx(-0.2 - 0.6)
    assert felt.latent("improve", g) == pytest.approx(2.8)
    assert felt.latent("prefer", g) == pytest.approx(1.0 - 0.6 - 1.5)
    with pytest.raises(StudyError, match="no model of scale 'fun'.*known: recognize"):
        felt.latent("fun", g)


@pytest.mark.parametrize(
    ("latent", "answer"), [(-9.0, 1), (1.49, 1), (1.51, 2), (4.0, 4), (6.6, 7), (99.0, 7)]
)
def test_an_ordinal_answer_is_the_latent_value_cut_halfway_between_answers(latent, answer) -> None:
    assert ordinal(latent, 1, 7) == answer


def test_a_bad_responder_is_refused_naming_the_parameter() -> None:
    with pytest.raises(StudyError, match="unknown responder 'gauss'.*known: experience, uniform"):
        ResponderConfig(model="gauss")
    with pytest.raises(StudyError, match="noise_sd must be finite and >= 0, got -1"):
        ResponderConfig(model="experience", noise_sd=-1.0)


_feature = st.floats(-2.0, 2.0, allow_nan=False)
_experience = st.builds(
    Experience,
    benefit=_feature,
    first_benefit=_feature,
    conflict=st.floats(0.0, 1.0),
    slowdown=_feature,
    improvement=_feature,
)


@settings(max_examples=60, deadline=None)
@given(
    felt=_experience,
    seed=st.integers(0, 2**32 - 1),
    low=st.integers(-3, 3),
    span=st.integers(1, 9),
    noise=st.floats(0.0, 3.0),
)
def test_answers_are_integers_within_the_scale_and_fixed_by_the_seed(
    felt, seed, low, span, noise
) -> None:
    config = ResponderConfig(model="experience", noise_sd=noise, bias_sd=noise)
    answers = experience_answers(felt, SCALES, low, low + span, config, np.random.default_rng(seed))
    assert len(answers) == sum(SCALES.values())
    assert all(isinstance(a, int) and low <= a <= low + span for a in answers)
    again = experience_answers(felt, SCALES, low, low + span, config, np.random.default_rng(seed))
    assert answers == again


@settings(max_examples=60, deadline=None)
@given(
    felt=_experience,
    step=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**32 - 1),
    bias=st.floats(0.0, 2.0),
)
def test_without_item_noise_answers_are_monotone_in_each_feature(felt, step, seed, bias) -> None:
    config = ResponderConfig(model="experience", noise_sd=0.0, bias_sd=bias)

    def answers(e: Experience) -> np.ndarray:
        return np.array(experience_answers(e, SCALES, 1, 7, config, np.random.default_rng(seed)))

    base = answers(felt)
    fields = felt.__dict__
    for name, sign in [
        ("benefit", 1),
        ("first_benefit", 1),
        ("improvement", 1),
        ("conflict", -1),
        ("slowdown", -1),
    ]:
        moved = answers(Experience(**{**fields, name: fields[name] + step}))
        assert np.all(sign * (moved - base) >= 0), name


def test_the_uniform_responder_draws_as_the_old_session_did() -> None:
    scales = {"recognize": 1, "prefer": 2}
    frame = synthetic_answers(scales, 1, 7, ResponderConfig(), [], np.random.default_rng(5))
    rng = np.random.default_rng(5)
    assert frame["value"].tolist() == [float(rng.integers(1, 8)) for _ in range(3)]
    assert frame["item"].tolist() == ["recognize_1", "prefer_1", "prefer_2"]
    assert frame["synthetic"].all()


def _survey(helped_effort: float, n: int, seed: int, *, synthetic: bool = False) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    frames = []
    for i in range(n):
        rows = _participant(helped_effort, rng)
        answers = synthetic_answers(SCALES, 1, 7, MODEL, rows, rng)
        frames.append(answers.assign(participant=f"S{i + 1:02d}", synthetic=synthetic))
    return pd.concat(frames, ignore_index=True)


def test_the_likert_pipeline_recovers_help_that_saves_effort_and_help_that_costs_it() -> None:
    good = _survey(0.3, 60, seed=1)
    bad = _survey(1.6, 60, seed=2)
    for scale in EXPERIENCE_SCALES:
        up = _signed_rank(
            good[good["scale"] == scale].groupby("participant")["value"].mean(), 4.0, "greater"
        )
        assert up.effect_size > 0 and up.p < 1e-3, scale
    for scale in ("recognize", "replicate", "return", "prefer"):  # bad help still improves
        down = _signed_rank(
            bad[bad["scale"] == scale].groupby("participant")["value"].mean(), 4.0, "less"
        )
        assert down.effect_size < 0 and down.p < 1e-3, scale
    everyone = sorted(good["participant"].unique())
    assert likert(good, LIKERT, everyone).verdict == "supported"
    assert likert(bad, LIKERT, everyone).verdict == "not supported"
    flagged = likert(good.assign(synthetic=True), LIKERT, everyone)
    assert flagged.verdict == "not evidence"


def test_with_no_experience_difference_the_likert_test_rejects_at_about_alpha() -> None:
    alpha, studies, n = 0.05, 400, 60  # n > 50: the normal approximation, fast
    rng = np.random.default_rng(7)
    rejected = above = 0
    for _ in range(studies):
        scores = []
        for _ in range(n):  # each person's experience varies around "no difference"
            b, b1, w, r = rng.normal(0.0, 0.05, 4)
            felt = Experience(benefit=b, first_benefit=b1, slowdown=w, improvement=r)
            answers = experience_answers(felt, {"prefer": 3}, 1, 7, MODEL, rng)
            scores.append(float(np.mean(answers)))
        try:
            result = _signed_rank(scores, 4.0, alpha=alpha)
        except DegenerateDataError:
            continue
        rejected += result.p < alpha
        above += result.p < alpha and result.effect_size > 0
    rate = rejected / studies
    se = np.sqrt(alpha * (1 - alpha) / studies)
    assert abs(rate - alpha) < 3.5 * se, rate
    assert min(above, rejected - above) >= rejected // 4  # both sides, not one


def test_scores_equally_far_above_and_below_neutral_tie_in_the_signed_rank_test() -> None:
    # item means in thirds: 13/3 - 4 and 4 - 11/3 differ in their last bits in floating point
    answers = np.random.default_rng(3).integers(1, 8, size=(30, 3))
    scores = answers.mean(axis=1)
    up = _signed_rank(scores, 4.0, "greater")
    # ranks do not change with the unit: the sums of the answers are exact integers
    exact = _signed_rank(answers.sum(axis=1), 12.0, "greater")
    assert up.p == pytest.approx(exact.p, rel=1e-12)
    survey = pd.DataFrame(
        {
            "participant": np.repeat([f"S{i:02d}" for i in range(30)], 3),
            "scale": "prefer",
            "item": np.tile(["prefer_1", "prefer_2", "prefer_3"], 30),
            "value": answers.ravel().astype(float),
        }
    )
    result = likert(survey, LIKERT, sorted(survey["participant"].unique()))
    assert result.tests[0].p == pytest.approx(up.p, rel=1e-12)  # the plan's test, same p
