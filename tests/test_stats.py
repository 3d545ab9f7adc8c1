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
    ContrastDetails,
    DegenerateDataError,
    InsufficientDataError,
    StatsError,
    TestResult,
    apa_report,
    contrast_test,
    cronbach_alpha,
    format_p,
    holm,
    likert_differences,
    mixed_model_trend,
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
# Contrast tests (every decision test of the plan)


def _contrast(values: object, **kwargs: object) -> TestResult:
    return contrast_test(values, comparison="c", contrast="a - b", claim="a is below b", **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("alternative", ["two-sided", "less", "greater"])
def test_the_t_contrast_is_scipys_one_sample_t_test(alternative: str) -> None:
    d = A - B
    result = _contrast(d, test="t", alternative=alternative, alpha=0.05)
    reference = sps.ttest_1samp(d, 0.0, alternative=alternative)
    assert result.test == "one-sample t-test"
    assert result.statistic == pytest.approx(reference.statistic, rel=1e-12)
    assert result.p == pytest.approx(reference.pvalue, rel=1e-12)
    assert result.df == (9.0,)
    assert result.effect == "dz"
    assert result.effect_size == pytest.approx(d.mean() / d.std(ddof=1), rel=1e-12)
    level = 0.95 if alternative == "two-sided" else 0.9
    interval = sps.ttest_1samp(d, 0.0).confidence_interval(level)
    assert result.ci is not None and result.ci.level == pytest.approx(level)
    assert (result.ci.low, result.ci.high) == pytest.approx((interval.low, interval.high))


@pytest.mark.parametrize("alternative", ["two-sided", "less", "greater"])
def test_the_wilcoxon_contrast_is_the_signed_rank_test_with_w_plus(alternative: str) -> None:
    d = A_SKEW - B_SKEW
    result = _contrast(d, test="wilcoxon", alternative=alternative, alpha=0.05)
    ranks = sps.rankdata(np.abs(d))
    w_plus = float(ranks[d > 0].sum())
    assert result.test == "Wilcoxon signed-rank"
    assert result.statistic == pytest.approx(w_plus)
    assert result.p == pytest.approx(sps.wilcoxon(d, alternative=alternative).pvalue, rel=1e-12)
    # rank-biserial r = (W+ - W-) / (W+ + W-): negative when a is mostly below b, for any side
    assert result.effect_size == pytest.approx((2 * w_plus - ranks.sum()) / ranks.sum())
    assert result.effect_size < 0


def test_the_prespecified_test_decides_and_the_other_is_the_sensitivity() -> None:
    d = A_SKEW - B_SKEW
    t = _contrast(d, test="t", alpha=0.05).to_dict()["extra"]
    w = _contrast(d, test="wilcoxon", alpha=0.05).to_dict()["extra"]
    assert t["sensitivity_test"] == "Wilcoxon signed-rank"
    assert t["sensitivity_p"] == pytest.approx(w["wilcoxon_p"])
    assert w["sensitivity_test"] == "one-sample t-test"
    assert w["sensitivity_p"] == pytest.approx(t["t_p"])


def test_the_contrast_verdict_says_whether_the_claim_is_shown() -> None:
    assert _contrast(A - B, alpha=0.05).verdict.startswith("a is below b: shown (p ")
    flat = _contrast(np.linspace(-0.01, 0.01, 10), alpha=0.05)
    assert flat.verdict.startswith("a is below b: not shown (p ")


def test_a_contrast_drops_missing_values_and_says_so() -> None:
    d = np.r_[A - B, np.nan, np.nan]
    result = _contrast(d)
    assert result.n == 10
    assert result.dropped.n == 2
    extra = result.to_dict()["extra"]
    assert extra["n_dropped"] == 2.0
    assert extra["dropped"] == "2 participant(s) with missing values dropped"


def test_bad_contrast_inputs_raise_precise_errors() -> None:
    assert issubclass(StatsError, AnalysisError)
    with pytest.raises(InsufficientDataError, match="2 finite value"):
        _contrast([1.0, 2.0, np.nan])
    with pytest.raises(DegenerateDataError, match="every contrast value equals"):
        _contrast(np.full(10, -0.1))
    with pytest.raises(StatsError, match="unknown test 'sign'"):
        _contrast(A - B, test="sign")
    with pytest.raises(StatsError):
        _contrast(A - B, alternative="lower")
    with pytest.raises(StatsError, match="one-dimensional"):
        _contrast(np.ones((3, 3)))


def test_likert_differences_tie_scores_equally_far_from_neutral() -> None:
    above, below = likert_differences([13 / 3, 11 / 3], 4.0)
    assert above == -below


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


# ---------------------------------------------------------------------------------------------
# Holm


def _result(p: float, alpha: float = 0.05) -> TestResult:
    return TestResult(
        test="one-sample t-test",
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
        (("t", -0.001, (9,), 0.999, "dz", -0.0004), "t(9) = 0.00, p = .999, dz = 0.00"),
    ],
)
def test_apa_reports_round_as_a_paper_prints(args: tuple, text: str) -> None:
    assert apa_report(*args) == text


def test_results_carry_their_apa_report() -> None:
    d = A - B
    result = _contrast(d, alternative="two-sided", alpha=0.05)
    t = sps.ttest_1samp(d, 0.0)
    dz = d.mean() / d.std(ddof=1)
    head = f"t(9) = {t.statistic:.2f}, p {format_p(t.pvalue)}, dz = {dz:.2f}"
    assert result.report.startswith(f"{head}; mean a - b = {d.mean():.3f}, 95% CI [")


def test_to_dict_is_json_safe() -> None:
    result = _result(0.01)
    details = ContrastDetails(
        contrast="a - b",
        mean=math.inf,
        sd=math.nan,
        median=0.0,
        t=1.0,
        t_df=9.0,
        t_p=0.01,
        wilcoxon_w=3.0,
        wilcoxon_p=0.02,
        r_rb=0.5,
        prespecified="t",
    )
    nan_result = replace(result, effect_size=math.nan, details=details)
    data = nan_result.to_dict()
    assert data["effect_size"] is None
    assert data["extra"]["mean"] is None and data["extra"]["sd"] is None
    assert data["extra"]["margin_units"] is None
    assert data["df"] == [9.0]
    json.dumps(data, allow_nan=False)
    json.dumps(_contrast(A - B).to_dict(), allow_nan=False)


def test_the_extra_of_stats_json_keeps_its_keys_and_order() -> None:
    keys = list(_contrast(A - B, alpha=0.05).to_dict()["extra"])
    assert keys == [
        "alpha",
        "alternative",
        "contrast",
        "mean",
        "sd",
        "median",
        "ci_level",
        "ci_low",
        "ci_high",
        "prespecified",
        "sensitivity_test",
        "sensitivity_p",
        "t",
        "t_df",
        "t_p",
        "wilcoxon_W",
        "wilcoxon_p",
        "r_rb",
        "margin_units",
        "n_dropped",
    ]
