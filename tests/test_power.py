"""Tests of analysis.power against statsmodels' power solved the other way."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from statsmodels.stats.power import TTestPower

from analysis.hypotheses import HypothesisResult
from analysis.power import (
    COLUMNS,
    WILCOXON_ARE,
    PowerError,
    f_power,
    power_analysis,
)
from analysis.stats import (
    TestResult,
    contrast_test,
    likert_differences,
    mixed_model_trend,
    rm_anova,
)

RNG_SEED = 4


def _pair(shift: float, sd: float = 0.2, n: int = 10) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(RNG_SEED)
    b = rng.normal(1.0, 0.2, n)
    return b + shift + rng.normal(0.0, sd, n), b


def _normal_pair(shift: float) -> tuple[np.ndarray, np.ndarray]:
    """A pair whose differences are exactly the shift plus fixed normal-looking noise."""
    noise = np.array([0.12, -0.2, 0.05, 0.31, -0.08, -0.15, 0.22, -0.02, 0.09, -0.27])
    b = np.linspace(0.8, 1.2, 10)
    return b + shift + noise, b


def _contrast(
    a: np.ndarray, b: np.ndarray, comparison: str = "c", alternative: str = "two-sided"
) -> TestResult:
    """The plan's contrast test of ``a - b`` (a pre-specified t-test) at alpha .05."""
    return contrast_test(
        a - b,
        comparison=comparison,
        contrast="a - b",
        claim="a differs from b",
        alpha=0.05,
        alternative=alternative,  # type: ignore[arg-type]
    )


def _analyse(*tests: TestResult) -> pd.DataFrame:
    return power_analysis([HypothesisResult("H1", "claim", "supported", list(tests), "summary")])


def _t_power(d: float, n: float, alternative: str) -> float:
    return float(TTestPower().power(effect_size=d, nobs=n, alpha=0.05, alternative=alternative))


def test_paired_t_sample_size_is_the_smallest_that_reaches_the_power() -> None:
    a, b = _normal_pair(-0.12)
    test = _contrast(a, b, "c", "less")
    assert test.test == "one-sample t-test"
    row = _analyse(test).iloc[0]
    n, dz = int(row["n_required"]), float(row["effect_size"])
    assert row["effect"] == "dz"
    assert dz == pytest.approx(test.effect_size)
    assert n > 10
    assert _t_power(dz, n, "smaller") >= 0.8
    assert _t_power(dz, n - 1, "smaller") < 0.8
    assert row["achieved_power"] == pytest.approx(_t_power(dz, 10, "smaller"), rel=1e-10)
    assert row["n_observed"] == 10


def test_two_sided_tests_need_more_participants_than_one_sided() -> None:
    a, b = _normal_pair(-0.12)
    one = _analyse(_contrast(a, b, "c", "less")).iloc[0]
    two_test = _contrast(a, b, "c")
    two = _analyse(two_test).iloc[0]
    dz = float(two["effect_size"])
    assert int(two["n_required"]) > int(one["n_required"])
    assert _t_power(dz, int(two["n_required"]), "two-sided") >= 0.8
    assert _t_power(dz, int(two["n_required"]) - 1, "two-sided") < 0.8


def test_rank_tests_are_scaled_by_the_wilcoxon_efficiency() -> None:
    scores = np.array([4.33, 5.0, 3.67, 4.67, 5.33, 4.0, 3.33, 4.67, 5.0, 4.33])
    test = contrast_test(
        likert_differences(scores, 4.0),
        comparison="c",
        contrast="score - 4",
        claim="scores differ from 4",
        test="wilcoxon",
        alpha=0.05,
        alternative="two-sided",
    )
    row = _analyse(test).iloc[0]
    dz, n = float(row["effect_size"]), int(row["n_required"])
    assert dz == pytest.approx((scores - 4.0).mean() / (scores - 4.0).std(ddof=1))
    assert _t_power(dz, n * WILCOXON_ARE, "two-sided") >= 0.8
    assert _t_power(dz, (n - 1) * WILCOXON_ARE, "two-sided") < 0.8
    assert "ARE" in row["basis"]


def test_an_effect_against_the_one_sided_hypothesis_needs_no_finite_sample() -> None:
    a, b = _normal_pair(0.12)  # a above b, but the test asks whether a is below b
    row = _analyse(_contrast(a, b, "c", "less")).iloc[0]
    assert row["n_required"] is pd.NA
    assert row["achieved_power"] < 0.05


def test_a_table_mixing_finite_and_missing_sizes_keeps_both() -> None:
    """One test with no finite size among others (pandas would make the column float NaN)."""
    against = _contrast(*_normal_pair(0.12), "against", "less")
    clear = _contrast(*_normal_pair(-0.3), "clear", "less")
    table = _analyse(clear, against, clear)
    assert str(table["n_required"].dtype) == "Int64"
    assert table["n_required"].isna().tolist() == [False, True, False]
    assert table["n_required"].iloc[0] == table["n_required"].iloc[2] >= 3


def test_an_effect_of_about_zero_needs_no_finite_sample() -> None:
    a, b = _normal_pair(0.0)
    a = a - (a - b).mean()  # exactly zero mean difference
    row = _analyse(_contrast(a, b, "c")).iloc[0]
    assert row["n_required"] is pd.NA


def test_the_f_power_with_two_conditions_is_the_two_sided_paired_t_power() -> None:
    a, b = _normal_pair(-0.12)
    frame = pd.DataFrame(
        {"s": np.tile(np.arange(10), 2), "c": np.repeat(["x", "y"], 10), "v": np.r_[a, b]}
    )
    anova = rm_anova(frame, "v", "c", "s", comparison="c")
    d = a - b
    dz = d.mean() / d.std(ddof=1)
    f2 = anova.effect_size / (1 - anova.effect_size)
    for n in (5, 10, 24):
        assert f_power(f2, n, 2, 10, 0.05) == pytest.approx(_t_power(dz, n, "two-sided"), rel=1e-6)
    row = _analyse(anova).iloc[0]
    t_row = _analyse(_contrast(a, b, "c")).iloc[0]
    assert int(row["n_required"]) == int(t_row["n_required"])


def test_rm_anova_sample_sizes_reach_the_power() -> None:
    rng = np.random.default_rng(RNG_SEED)
    wide = rng.normal(0.0, 0.3, (10, 3)) + np.array([0.0, 0.15, 0.3]) + rng.normal(0, 1, (10, 1))
    frame = pd.DataFrame(
        {"s": np.repeat(np.arange(10), 3), "c": np.tile(["r1", "r2", "r3"], 10), "v": wide.ravel()}
    )
    test = rm_anova(frame, "v", "c", "s", comparison="c")
    row = _analyse(test).iloc[0]
    n = int(row["n_required"])
    eta = test.effect_size
    f2 = eta / (1 - eta)
    assert f_power(f2, n, 3, 10, 0.05) >= 0.8
    assert f_power(f2, n - 1, 3, 10, 0.05) < 0.8
    assert row["achieved_power"] == pytest.approx(f_power(f2, 10, 3, 10, 0.05))


def test_mixed_model_slope_uses_its_z_per_participant() -> None:
    rng = np.random.default_rng(RNG_SEED)
    frame = pd.DataFrame({"s": np.repeat(np.arange(8), 9), "t": np.tile(np.arange(9.0), 8)}).assign(
        y=lambda f: 1.0 - 0.01 * f["t"] + rng.normal(0, 0.1, len(f))
    )
    test = mixed_model_trend(frame, "y", "t", "s", comparison="c", alternative="less")
    row = _analyse(test).iloc[0]
    d = test.statistic / math.sqrt(8)
    assert float(row["effect_size"]) == pytest.approx(d)
    n = int(row["n_required"])
    assert n > 8
    assert _t_power(d, n, "smaller") >= 0.8 > _t_power(d, n - 1, "smaller")


def test_power_analysis_returns_the_documented_columns() -> None:
    a, b = _pair(-0.1)
    table = _analyse(
        _contrast(a, b, "one", "less"),
        _contrast(a, b, "two"),
    )
    assert list(table.columns) == list(COLUMNS)
    assert table["n_required"].dtype == "Int64"
    assert table["comparison"].tolist() == ["one", "two"]
    assert (table["hypothesis"] == "H1").all()
    assert power_analysis([]).empty


def test_power_and_alpha_are_checked() -> None:
    with pytest.raises(PowerError, match="power must lie in"):
        power_analysis([], power=1.2)
    with pytest.raises(PowerError, match="alpha must lie in"):
        power_analysis([], alpha=0.0)


# ------------------------------------------------- issue 13: floors, no crash, rule power


def test_a_huge_effect_gives_a_sample_size_and_no_crash() -> None:
    """Why: solve_power returned NaN for |dz| above about 5.5 and int(NaN) crashed."""
    from analysis.power import t_power, t_sample_size

    for d, alternative in ((9.6, "two-sided"), (-9.6, "less"), (60.0, "greater")):
        n = t_sample_size(d, 0.8, 0.05, alternative)
        assert n is not None and 2 <= n <= 3
        assert t_power(d, n + 5, 0.05, alternative) > 0.99  # finite where statsmodels gives NaN
    d = np.array([-0.50, -0.52, -0.49, -0.51, -0.50, -0.505])  # dz about -60
    from analysis.stats import contrast_test

    test = contrast_test(d, comparison="c", contrast="d", claim="below")
    row = _analyse(test).iloc[0]
    assert int(row["n_required"]) == 3 and bool(row["floor"])


@pytest.mark.parametrize(
    ("alpha", "alternative", "expected"),
    [(0.05, "less", 5), (0.025, "less", 6), (0.05, "two-sided", 6), (0.01, "greater", 7)],
)
def test_the_fewest_participants_an_exact_wilcoxon_can_decide_with(
    alpha: float, alternative: str, expected: int
) -> None:
    from scipy import stats as sps

    from analysis.power import wilcoxon_min_n

    assert wilcoxon_min_n(alpha, alternative) == expected
    sign = 1.0 if alternative == "greater" else -1.0
    best = sps.wilcoxon(sign * np.arange(1.0, expected + 1), alternative=alternative).pvalue
    worse = sps.wilcoxon(sign * np.arange(1.0, expected), alternative=alternative).pvalue
    assert best < alpha <= worse


def test_a_wilcoxon_test_never_needs_fewer_than_it_can_decide_with() -> None:
    from analysis.stats import contrast_test

    d = np.array([-1.0, -1.1, -0.9, -1.05, -0.95, -1.02, -0.98, -1.01])
    test = contrast_test(d, comparison="c", contrast="d", claim="below", test="wilcoxon")
    row = _analyse(test).iloc[0]
    assert int(row["n_required"]) == 6
    assert "exact Wilcoxon" in row["floor_reason"]


def test_the_rule_power_counts_every_test_holm_and_all_must_pass() -> None:
    """The rule's power is below the weakest single test's, and Holm lowers it further."""
    from dataclasses import replace as dc_replace

    from support.study_tables import make_trials

    from analysis.hypotheses.features import rule_features
    from analysis.plan import default_plan
    from analysis.power import simulate

    h1 = default_plan().hypotheses[0]
    trials = make_trials(noise=0.4, n=10)
    trials["effort"] = trials["effort"].abs()  # effort is never negative: the rules refuse it
    features = rule_features(trials, None, h1)
    n, n_sim = 8, 4000
    holm = simulate(features, h1, n, n_sim, np.random.default_rng(1))
    plain = simulate(
        features, dc_replace(h1, correction="none"), n, n_sim, np.random.default_rng(1)
    )
    singles = []
    for j in range(features.contrasts.shape[1]):
        one = dc_replace(features, contrasts=features.contrasts[:, [j]])
        singles.append(simulate(one, h1, n, n_sim, np.random.default_rng(1)))
    assert holm <= plain + 1e-12
    assert plain <= min(singles) + 1e-12


def test_rule_power_is_seeded_and_respects_the_plans_minimum() -> None:
    from support.study_tables import make_survey, make_trials

    from analysis.plan import default_plan
    from analysis.power import rule_power

    trials = make_trials(n=5)
    first = rule_power(trials, make_survey(), default_plan(), n_sim=200, seed=3)
    again = rule_power(trials, make_survey(), default_plan(), n_sim=200, seed=3)
    pd.testing.assert_frame_equal(first, again)
    h1 = first[first["hypothesis"] == "H1"].iloc[0]
    assert int(h1["n_required"]) == 8 and bool(h1["floor"])  # the good truth: the floor
    assert "min_complete" in h1["floor_reason"] and "Monte Carlo" in h1["basis"]


def test_a_null_effect_never_reaches_the_power() -> None:
    from support.study_tables import make_trials

    from analysis.plan import default_plan
    from analysis.power import rule_power

    def null(phase: str, condition: str, repetition: int) -> float:
        return 1.0

    table = rule_power(make_trials(null, n=10, noise=0.2), None, default_plan(), n_sim=200)
    h1 = table[table["hypothesis"] == "H1"].iloc[0]
    assert pd.isna(h1["n_required"]) and h1["power_at_observed"] < 0.1
    assert "power < 0.8 up to n = 100" in h1["basis"]


def test_observed_power_carries_an_interval_that_shows_it_is_not_the_true_power() -> None:
    """Why: on 12 replicate studies of one truth observed power ranged 0.03-0.97."""
    from support.study_tables import make_trials

    from analysis.plan import default_plan
    from analysis.power import rule_power

    trials = make_trials(noise=0.6, n=10)
    trials["effort"] = trials["effort"].abs()
    table = rule_power(trials, None, default_plan(), n_sim=200)
    rows = table[table["rule"] != "likert"]
    assert (rows["observed_power_low"] <= rows["observed_power_high"]).all()
    # a middling effect at n = 10: the interval spans much of [0, 1]
    wide = rows["observed_power_high"] - rows["observed_power_low"]
    assert (wide > 0.3).any(), rows[["hypothesis", "observed_power_low", "observed_power_high"]]
    assert rows["basis"].str.contains("OBSERVED power").all()
    # an overwhelming effect: every plausible truth passes every test
    strong = rule_power(make_trials(noise=0.001, n=10), None, default_plan(), n_sim=200)
    h3 = strong[strong["hypothesis"] == "H3"].iloc[0]
    assert h3["observed_power_low"] == 1.0


def test_the_default_number_of_simulated_studies_gives_a_0_1_interval() -> None:
    from analysis.stats.binomial import wilson_interval
    from study.cli import build_parser
    from study.commands.studies import sizing

    args = build_parser().parse_args(["power", "--simulate", "protocols/paper.yaml"])
    studies = sizing(args)["studies"]  # what the command plans without --studies or --precision
    low, high = wilson_interval(studies // 2, studies)  # the widest: p = 0.5
    assert high - 0.5 <= 0.1 and 0.5 - low <= 0.1
    assert studies >= 1.96**2 * 0.25 / 0.1**2 - 0.5  # the normal approximation's 96
