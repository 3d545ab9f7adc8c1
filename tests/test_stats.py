"""Tests of analysis.stats against independent references (scipy, numpy formulas)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from analysis.errors import AnalysisError
from analysis.stats import (
    DegenerateDataError,
    InsufficientDataError,
    OneSampleDetails,
    StatsError,
    TestResult,
    apa_report,
    cronbach_alpha,
    equivalence,
    format_p,
    friedman,
    holm,
    mixed_model_trend,
    non_inferiority,
    one_sample_wilcoxon,
    paired_comparison,
    posthoc_wilcoxon,
    repeated_measures,
    rm_anova,
)

# Ten participants, two conditions; the differences a - b are close to normal.
A = np.array([0.62, 0.55, 0.71, 0.48, 0.66, 0.59, 0.74, 0.52, 0.61, 0.69])
B = np.array([0.95, 0.83, 1.02, 0.90, 0.88, 1.05, 0.97, 0.79, 1.01, 0.92])
# One large outlier makes the differences clearly non-normal.
A_SKEW = np.array([1.00, 1.02, 0.98, 1.01, 0.99, 1.03, 0.97, 1.00, 1.02, 3.50])
B_SKEW = np.array([1.10, 1.09, 1.12, 1.08, 1.11, 1.10, 1.13, 1.07, 1.12, 1.10])


def long_table(wide: np.ndarray, levels: list[str] | None = None) -> pd.DataFrame:
    n, k = wide.shape
    levels = levels or [f"c{j}" for j in range(k)]
    return pd.DataFrame(
        {
            "subject": np.repeat([f"S{i:02d}" for i in range(n)], k),
            "condition": np.tile(levels, n),
            "y": wide.ravel(),
        }
    )


# ---------------------------------------------------------------------------------------------
# Paired comparisons


@pytest.mark.parametrize("alternative", ["two-sided", "less", "greater"])
def test_paired_comparison_is_the_t_test_of_scipy_for_normal_differences(alternative: str) -> None:
    assert sps.shapiro(A - B).pvalue >= 0.05  # precondition: the t-test is chosen
    result = paired_comparison(A, B, comparison="c", alternative=alternative)  # type: ignore[arg-type]
    reference = sps.ttest_rel(A, B, alternative=alternative)
    wilcoxon = sps.wilcoxon(A, B, alternative=alternative)
    d = A - B
    assert result.test == "paired t-test"
    assert result.statistic == pytest.approx(reference.statistic, rel=1e-10)
    assert result.p == pytest.approx(reference.pvalue, rel=1e-10)
    assert result.df == (9.0,)
    assert result.n == 10
    assert result.effect == "dz"
    assert result.effect_size == pytest.approx(d.mean() / d.std(ddof=1), rel=1e-12)
    assert result.details.wilcoxon_w == pytest.approx(wilcoxon.statistic)
    assert result.details.wilcoxon_p == pytest.approx(wilcoxon.pvalue, rel=1e-10)
    assert result.details.normality_p == pytest.approx(sps.shapiro(d).pvalue, rel=1e-10)
    assert result.alpha == 0.05 and result.alternative == alternative
    assert result.ci is not None and result.ci.level == 0.95


def test_paired_comparison_switches_to_wilcoxon_when_the_differences_are_not_normal() -> None:
    d = A_SKEW - B_SKEW
    assert sps.shapiro(d).pvalue < 0.05
    result = paired_comparison(A_SKEW, B_SKEW, comparison="c", alternative="less")
    reference = sps.wilcoxon(A_SKEW, B_SKEW, alternative="less")
    ranks = sps.rankdata(np.abs(d))
    r_rb = (ranks[d > 0].sum() - ranks[d < 0].sum()) / ranks.sum()
    assert result.test == "Wilcoxon signed-rank"
    assert result.df is None
    assert result.statistic == pytest.approx(reference.statistic)
    assert result.p == pytest.approx(reference.pvalue, rel=1e-10)
    assert result.effect == "r_rb"
    assert result.effect_size == pytest.approx(r_rb, rel=1e-12)
    assert result.details.t_p == pytest.approx(
        sps.ttest_rel(A_SKEW, B_SKEW, alternative="less").pvalue, rel=1e-10
    )


@pytest.mark.parametrize("alternative", ["two-sided", "less", "greater"])
def test_rank_biserial_is_negative_when_a_is_below_b_whatever_the_alternative(
    alternative: str,
) -> None:
    result = paired_comparison(A_SKEW, B_SKEW, comparison="c", alternative=alternative)  # type: ignore[arg-type]
    assert result.effect_size < 0


def test_paired_comparison_says_which_condition_is_lower_in_the_verdict() -> None:
    result = paired_comparison(
        A, B, comparison="c", labels=("sari", "noassist"), alternative="less", measure="effort"
    )
    assert result.verdict.startswith("sari has a lower effort than noassist")
    flat = paired_comparison(A, A + np.linspace(-0.01, 0.01, 10), comparison="c", labels=("x", "y"))
    assert flat.verdict.startswith("no significant difference in value between x and y")


def test_paired_comparison_drops_incomplete_pairs_and_says_so() -> None:
    a, b = A.copy(), B.copy()
    a[2], b[7] = np.nan, np.nan
    result = paired_comparison(a, b, comparison="c")
    keep = np.ones(10, bool)
    keep[[2, 7]] = False
    assert result.n == 8
    assert result.dropped.n == 2
    assert "2 participant(s)" in str(result.extra()["dropped"])
    assert result.p == pytest.approx(sps.ttest_rel(A[keep], B[keep]).pvalue, rel=1e-10)


def test_bad_inputs_raise_precise_errors() -> None:
    with pytest.raises(InsufficientDataError, match="2 complete pair"):
        paired_comparison([1.0, 2.0, np.nan], [2.0, 3.5, 1.0], comparison="c")
    with pytest.raises(DegenerateDataError, match="every difference"):
        paired_comparison(A, A - 0.1, comparison="c")
    with pytest.raises(StatsError, match="pair up"):
        paired_comparison(A, B[:5], comparison="c")
    with pytest.raises(StatsError, match="unknown alternative 'lower'"):
        paired_comparison(A, B, comparison="c", alternative="lower")  # type: ignore[arg-type]
    assert issubclass(StatsError, AnalysisError)


# ---------------------------------------------------------------------------------------------
# Non-inferiority and equivalence


def test_non_inferiority_is_the_one_sided_t_test_of_the_shifted_differences() -> None:
    a = B - 0.3 + np.linspace(-0.05, 0.05, 10)  # a lower than b: clearly non-inferior
    d = a - B
    result = non_inferiority(a, B, margin=0.1, comparison="c", labels=("sari", "bayes"))
    reference = sps.ttest_1samp(d, 0.1, alternative="less")
    assert result.test == "TOST non-inferiority"
    assert result.statistic == pytest.approx(reference.statistic, rel=1e-10)
    assert result.p == pytest.approx(reference.pvalue, rel=1e-10)
    assert result.df == (9.0,)
    assert result.details.margin == 0.1
    assert result.details.dz_shifted == pytest.approx((d.mean() - 0.1) / d.std(ddof=1))
    ci = sps.ttest_1samp(d, 0.0).confidence_interval(0.90)
    assert result.ci.high == pytest.approx(ci.high)
    assert result.details.boot_ci.low <= d.mean() <= result.details.boot_ci.high
    assert "margin 0.1" in result.verdict
    assert result.verdict.startswith("sari is no worse than bayes")


def test_non_inferiority_fails_when_a_is_worse_than_the_margin() -> None:
    a = B + 0.3 + np.linspace(-0.05, 0.05, 10)
    result = non_inferiority(a, B, margin=0.1, comparison="c", labels=("sari", "bayes"))
    assert result.p > 0.5
    assert result.verdict.startswith("sari is not shown to be no worse than bayes")
    assert result.ci.high > 0.1


def test_non_inferiority_agrees_with_its_confidence_bound() -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        a, b = rng.normal(1.0, 0.2, 12), rng.normal(1.0, 0.2, 12)
        result = non_inferiority(a, b, margin=0.1, comparison="c")
        assert (result.p < 0.05) == (result.ci.high < 0.1)


def test_non_inferiority_when_higher_is_better_tests_the_other_side() -> None:
    a = B - 0.05 + np.linspace(-0.02, 0.02, 10)
    result = non_inferiority(a, B, margin=0.2, comparison="c", lower_is_better=False)
    reference = sps.ttest_1samp(a - B, -0.2, alternative="greater")
    assert result.p == pytest.approx(reference.pvalue, rel=1e-10)


def test_non_inferiority_rejects_a_non_positive_margin() -> None:
    with pytest.raises(StatsError, match="margin must be a positive number"):
        non_inferiority(A, B, margin=0.0, comparison="c")


def test_equivalence_is_two_one_sided_t_tests() -> None:
    a = B + np.linspace(-0.05, 0.06, 10)
    d = a - B
    result = equivalence(a, B, bound=0.1, comparison="c")
    low = sps.ttest_1samp(d, -0.1, alternative="greater")
    high = sps.ttest_1samp(d, 0.1, alternative="less")
    assert result.p == pytest.approx(max(low.pvalue, high.pvalue), rel=1e-10)
    assert result.details.p_lower == pytest.approx(low.pvalue, rel=1e-10)
    assert result.details.p_upper == pytest.approx(high.pvalue, rel=1e-10)
    worst = low if low.pvalue >= high.pvalue else high
    assert result.statistic == pytest.approx(worst.statistic, rel=1e-10)


# ---------------------------------------------------------------------------------------------
# Repeated measures


# Eight participants, three conditions; the third condition's spread differs.
RM = np.array(
    [
        [4.0, 5.0, 9.0],
        [3.0, 5.0, 4.0],
        [5.0, 6.0, 10.0],
        [4.0, 6.0, 6.0],
        [6.0, 7.0, 12.0],
        [5.0, 5.0, 5.0],
        [3.0, 4.0, 9.0],
        [4.0, 6.0, 7.0],
    ]
)


def _sums_of_squares(wide: np.ndarray) -> tuple[float, float, int, int]:
    n, k = wide.shape
    grand = wide.mean()
    ss_total = ((wide - grand) ** 2).sum()
    ss_cond = n * ((wide.mean(axis=0) - grand) ** 2).sum()
    ss_subj = k * ((wide.mean(axis=1) - grand) ** 2).sum()
    return ss_cond, ss_total - ss_cond - ss_subj, k - 1, (n - 1) * (k - 1)


def _gg_epsilon(wide: np.ndarray) -> tuple[float, float]:
    """Greenhouse-Geisser epsilon and Mauchly's W from orthonormal contrasts."""
    k = wide.shape[1]
    helmert = np.array([[1.0, -1.0, 0.0], [1.0, 1.0, -2.0]])[: k - 1]
    contrasts = helmert / np.linalg.norm(helmert, axis=1, keepdims=True)
    m = contrasts @ np.cov(wide, rowvar=False) @ contrasts.T
    eps = np.trace(m) ** 2 / ((k - 1) * np.trace(m @ m))
    mauchly = np.linalg.det(m) / (np.trace(m) / (k - 1)) ** (k - 1)
    return float(eps), float(mauchly)


def test_rm_anova_matches_the_hand_computed_sums_of_squares() -> None:
    ss_cond, ss_err, df1, df2 = _sums_of_squares(RM)
    f_value = (ss_cond / df1) / (ss_err / df2)
    result = rm_anova(
        long_table(RM), "y", "condition", "subject", comparison="c", correction="never"
    )
    assert result.test == "repeated-measures ANOVA"
    assert result.statistic == pytest.approx(f_value, rel=1e-10)
    assert result.df == (2.0, 14.0)
    assert result.p == pytest.approx(sps.f.sf(f_value, df1, df2), rel=1e-8)
    assert result.effect == "eta_p2"
    assert result.effect_size == pytest.approx(ss_cond / (ss_cond + ss_err), rel=1e-10)
    assert result.n == 8
    assert result.details.means["c2"] == pytest.approx(RM[:, 2].mean())


def test_rm_anova_greenhouse_geisser_matches_the_contrast_covariance() -> None:
    eps, mauchly = _gg_epsilon(RM)
    ss_cond, ss_err, df1, df2 = _sums_of_squares(RM)
    f_value = (ss_cond / df1) / (ss_err / df2)
    result = rm_anova(
        long_table(RM), "y", "condition", "subject", comparison="c", correction="always"
    )
    assert result.details.epsilon_gg == pytest.approx(eps, rel=1e-8)
    assert result.details.mauchly_w == pytest.approx(mauchly, rel=1e-8)
    assert result.df == pytest.approx((df1 * eps, df2 * eps), rel=1e-8)
    assert result.p == pytest.approx(sps.f.sf(f_value, df1 * eps, df2 * eps), rel=1e-8)
    assert result.details.gg_applied is True
    assert "Greenhouse-Geisser" in str(result.details.correction)


def test_rm_anova_corrects_automatically_only_when_mauchly_rejects_sphericity() -> None:
    rng = np.random.default_rng(3)
    spherical = rng.normal(0.0, 1.0, (12, 3)) + rng.normal(0.0, 1.0, (12, 1))
    base = rng.normal(0.0, 1.0, (12, 1))
    skewed = np.hstack([base, base + 0.01 * rng.normal(size=(12, 1)), rng.normal(0, 3, (12, 1))])
    auto_ok = rm_anova(long_table(spherical), "y", "condition", "subject", comparison="c")
    auto_bad = rm_anova(long_table(skewed), "y", "condition", "subject", comparison="c")
    assert auto_ok.details.mauchly_p >= 0.05 and auto_ok.details.gg_applied is False
    assert auto_ok.df == (2.0, 22.0)
    assert auto_bad.details.mauchly_p < 0.05 and auto_bad.details.gg_applied is True
    assert auto_bad.df is not None and auto_bad.df[0] < 2.0


def test_rm_anova_drops_participants_with_a_missing_condition() -> None:
    table = long_table(RM)
    table = table[~((table["subject"] == "S03") & (table["condition"] == "c1"))]
    result = rm_anova(table, "y", "condition", "subject", comparison="c")
    assert result.n == 7
    assert "S03" in str(result.extra()["dropped"])
    assert result.statistic == pytest.approx(
        rm_anova(
            long_table(np.delete(RM, 3, axis=0)), "y", "condition", "subject", comparison="c"
        ).statistic
    )


def test_rm_anova_refuses_several_rows_per_cell() -> None:
    table = long_table(RM)
    with pytest.raises(StatsError, match="aggregate the trials first"):
        rm_anova(pd.concat([table, table]), "y", "condition", "subject", comparison="c")
    with pytest.raises(StatsError, match="missing column"):
        rm_anova(table, "effort", "condition", "subject", comparison="c")


def test_friedman_matches_scipy_including_ties() -> None:
    n, k = RM.shape
    result = friedman(long_table(RM), "y", "condition", "subject", comparison="c")
    reference = sps.friedmanchisquare(*RM.T)
    assert result.test == "Friedman"
    assert result.statistic == pytest.approx(reference.statistic, rel=1e-10)
    assert result.p == pytest.approx(reference.pvalue, rel=1e-10)
    assert result.df == (2.0,)
    assert result.effect == "kendall_w"
    assert result.effect_size == pytest.approx(reference.statistic / (n * (k - 1)), rel=1e-10)


def test_repeated_measures_picks_friedman_for_non_normal_residuals() -> None:
    rng = np.random.default_rng(11)
    wide = rng.normal(0.0, 0.1, (12, 3)) + np.array([0.0, 0.2, 0.4])
    wide[0, 2] += 5.0  # one wild value
    table = long_table(wide)
    result = repeated_measures(table, "y", "condition", "subject", comparison="c")
    assert result.test == "Friedman"
    assert result.choice.normality_p < 0.05
    assert result.choice.other.test == "repeated-measures ANOVA"
    normal = repeated_measures(long_table(RM), "y", "condition", "subject", comparison="c")
    assert normal.test == "repeated-measures ANOVA"


def test_posthoc_wilcoxon_tests_every_pair_and_corrects_with_holm() -> None:
    results = posthoc_wilcoxon(long_table(RM), "y", "condition", "subject")
    pairs = [(0, 1), (0, 2), (1, 2)]
    raw = [sps.wilcoxon(RM[:, i], RM[:, j]).pvalue for i, j in pairs]
    assert [r.comparison for r in results] == ["y: c0 vs c1", "y: c0 vs c2", "y: c1 vs c2"]
    assert [r.p for r in results] == pytest.approx(raw, rel=1e-10)
    order = np.argsort(raw)
    expected = np.empty(3)
    running = 0.0
    for rank, idx in enumerate(order):
        running = max(running, min(1.0, (3 - rank) * raw[idx]))
        expected[idx] = running
    assert [r.p_corrected for r in results] == pytest.approx(expected, rel=1e-10)


# ---------------------------------------------------------------------------------------------
# Holm


def _result(p: float, alpha: float = 0.05) -> TestResult:
    return TestResult(
        test="paired t-test",
        comparison=f"p={p}",
        statistic=1.0,
        df=(9.0,),
        p=p,
        p_corrected=None,
        effect="dz",
        effect_size=0.5,
        n=10,
        verdict="x has a lower value than y (p = ...)",
        report="t(9) = 1.00",
        alpha=alpha,
    )


def test_holm_matches_a_hand_computed_example() -> None:
    # Sorted: .005, .010, .030, .040 times 4, 3, 2, 1 = .020, .030, .060, .040;
    # running maximum: .020, .030, .060, .060.
    results = holm([_result(0.01), _result(0.04), _result(0.03), _result(0.005)])
    assert [r.p_corrected for r in results] == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert [r.p for r in results] == [0.01, 0.04, 0.03, 0.005]
    assert results[1].verdict.endswith("; not significant after Holm correction (p_Holm = .060)")
    assert results[0].verdict == "x has a lower value than y (p = ...)"
    assert results[1].report == "t(9) = 1.00, p_Holm = .060"
    assert results[0].significant() and not results[1].significant()


def test_holm_caps_at_one_and_leaves_nan_out_of_the_family() -> None:
    results = holm([_result(0.6), _result(0.7), _result(math.nan)])
    assert [r.p_corrected for r in results[:2]] == pytest.approx([1.0, 1.0])
    assert results[2].p_corrected is not None and math.isnan(results[2].p_corrected)
    assert holm([]) == []


# ---------------------------------------------------------------------------------------------
# Mixed model, one-sample test, reliability


def test_mixed_model_slope_and_z_match_the_within_participant_regression() -> None:
    rng = np.random.default_rng(5)
    n, times = 8, np.arange(9.0)
    intercepts = rng.normal(1.0, 0.3, n)
    y = intercepts[:, None] - 0.04 * times + rng.normal(0.0, 0.1, (n, times.size))
    frame = pd.DataFrame(
        {
            "participant": np.repeat([f"S{i}" for i in range(n)], times.size),
            "repetition": np.tile(times, n),
            "effort": y.ravel(),
        }
    )
    result = mixed_model_trend(
        frame, "effort", "repetition", "participant", comparison="c", alternative="less"
    )
    # Balanced design: the REML slope is the pooled least-squares slope, and its variance the
    # residual mean square of the model with one intercept per participant over Sxx.
    slope = np.polyfit(frame["repetition"], frame["effort"], 1)[0]
    design = np.hstack([np.kron(np.eye(n), np.ones((times.size, 1))), frame[["repetition"]]])
    coef, sse, *_ = np.linalg.lstsq(design, frame["effort"].to_numpy(), rcond=None)
    mse = sse[0] / (n * times.size - n - 1)
    se = math.sqrt(mse / (n * ((times - times.mean()) ** 2).sum()))
    assert coef[-1] == pytest.approx(slope, rel=1e-10)
    assert result.test == "linear mixed model"
    assert result.effect == "slope"
    assert result.effect_size == pytest.approx(slope, rel=1e-4)
    assert result.details.se == pytest.approx(se, rel=1e-3)
    assert result.statistic == pytest.approx(slope / se, rel=1e-3)
    assert result.p == pytest.approx(sps.norm.cdf(slope / se), rel=1e-2)
    assert result.ci.low < slope < result.ci.high
    assert result.n == n
    assert result.df is None
    assert result.verdict.startswith("effort falls over repetition")


def test_mixed_model_drops_missing_rows_and_needs_a_time_that_varies() -> None:
    frame = pd.DataFrame(
        {"s": np.repeat(["a", "b", "c", "d"], 3), "t": np.tile([0, 1, 2], 4), "y": np.arange(12.0)}
    )
    frame.loc[0, "y"] = np.nan
    frame["y"] += np.tile([0.0, 0.3, -0.2], 4)
    result = mixed_model_trend(frame, "y", "t", "s", comparison="c")
    assert result.details.n_rows_dropped == 1
    assert result.details.n_obs == 11
    with pytest.raises(InsufficientDataError, match="single value"):
        mixed_model_trend(frame.assign(t=1), "y", "t", "s", comparison="c")


def test_one_sample_wilcoxon_matches_scipy_against_the_neutral_point() -> None:
    scores = np.array([5.0, 5.33, 6.0, 4.67, 5.67, 3.67, 6.33, 5.0, 4.33, 6.0])
    result = one_sample_wilcoxon(scores, mu=4.0, comparison="c", label="recognize ratings")
    reference = sps.wilcoxon(scores - 4.0)
    assert result.test == "one-sample Wilcoxon"
    assert result.statistic == pytest.approx(reference.statistic)
    assert result.p == pytest.approx(reference.pvalue, rel=1e-10)
    assert result.effect_size > 0
    assert result.verdict.startswith("recognize ratings lie above 4")
    with pytest.raises(DegenerateDataError, match="every value equals mu = 4"):
        one_sample_wilcoxon(np.full(5, 4.0), mu=4.0, comparison="c")


def test_cronbach_alpha_matches_the_formula() -> None:
    rng = np.random.default_rng(2)
    latent = rng.normal(0.0, 1.0, (15, 1))
    items = latent + rng.normal(0.0, 0.7, (15, 4))
    k = items.shape[1]
    expected = k / (k - 1) * (1 - items.var(axis=0, ddof=1).sum() / items.sum(axis=1).var(ddof=1))
    alpha, (low, high) = cronbach_alpha(pd.DataFrame(items))
    assert alpha == pytest.approx(expected, rel=1e-10)
    assert low < alpha < high
    with pytest.raises(InsufficientDataError, match="1 item"):
        cronbach_alpha(pd.DataFrame(items[:, :1]))


# ---------------------------------------------------------------------------------------------
# Reports


@pytest.mark.parametrize(
    ("p", "text"),
    [
        (0.0344, ".034"),
        (0.0004, "< .001"),
        (0.001, ".001"),
        (0.05, ".050"),
        (0.5, ".500"),
        (0.9996, "> .999"),
        (math.nan, "n/a"),
    ],
)
def test_format_p_prints_three_decimals_without_leading_zero(p: float, text: str) -> None:
    assert format_p(p) == text


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (("t", -4.2149, (9,), 0.00213, "dz", -1.3333), "t(9) = -4.21, p = .002, dz = -1.33"),
        (
            ("F", 4.1, (1.4123, 12.6456), 0.0341, "eta_p2", 0.3149),
            "F(1.4, 12.6) = 4.10, p = .034, ηp² = .31",
        ),
        (("F", 12.0, (2, 18), 0.00002, "eta_p2", 0.57), "F(2, 18) = 12.00, p < .001, ηp² = .57"),
        (("W", 3, None, 0.0137, "r_rb", -0.8909), "W = 3.0, p = .014, r = -.89"),
        (("χ²", 6.2, (2,), 0.045, "kendall_w", 0.31), "χ²(2) = 6.20, p = .045, W = .31"),
        (("t", -0.001, (9,), 0.999, "dz", -0.0004), "t(9) = 0.00, p = .999, dz = 0.00"),
    ],
)
def test_apa_reports_round_as_a_paper_prints(args: tuple, text: str) -> None:
    assert apa_report(*args) == text


def test_results_carry_their_apa_report() -> None:
    result = paired_comparison(A, B, comparison="c")
    t = sps.ttest_rel(A, B)
    d = A - B
    dz = d.mean() / d.std(ddof=1)
    assert result.report == f"t(9) = {t.statistic:.2f}, p {format_p(t.pvalue)}, dz = {dz:.2f}"


def test_to_dict_is_json_safe() -> None:
    result = _result(0.01)
    details = OneSampleDetails(mu=4.0, median=math.inf, mean=5.0, dz=math.nan)
    nan_result = replace(result, effect_size=math.nan, details=details)
    data = nan_result.to_dict()
    assert data["effect_size"] is None
    assert data["extra"]["median"] is None and data["extra"]["dz"] is None
    assert data["df"] == [9.0]
    json.dumps(data, allow_nan=False)
    json.dumps(paired_comparison(A, B, comparison="c").to_dict(), allow_nan=False)


def test_the_extra_of_stats_json_keeps_its_keys_and_order() -> None:
    result = paired_comparison(A, B, comparison="c", alternative="less")
    keys = list(result.to_dict()["extra"])
    assert keys[:4] == ["alternative", "alpha", "normality_test", "normality_p"]
    assert keys[-4:] == ["chosen", "wilcoxon_W", "wilcoxon_p", "r_rb"]
    ni = non_inferiority(A, B, margin=0.5, comparison="c").to_dict()["extra"]
    assert list(ni)[:3] == ["alternative", "alpha", "margin"]
    assert ni["ci_level"] == pytest.approx(0.9)
