"""The typed numbers of each kind of test, carried by a :class:`TestResult`.

Each record writes itself as the ``"extra"`` object of ``stats.json``
(``record``), in the key order the report has always used.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from analysis.stats.results import TestResult

Record = dict[str, float | str | bool]
"""The ``"extra"`` object of a test in ``stats.json``."""


@dataclass(frozen=True)
class Interval:
    """A confidence interval.

    Attributes:
        low: Lower bound.
        high: Upper bound.
        level: Confidence level, e.g. 0.95.
    """

    low: float
    high: float
    level: float


@dataclass(frozen=True)
class Dropped:
    """Participants left out of a test for a missing value.

    Attributes:
        n: How many.
        ids: Who, when known.
    """

    n: int = 0
    ids: tuple[str, ...] = ()

    def record(self) -> Record:
        """``n_dropped`` and, when some were dropped, the sentence that says so."""
        out: Record = {"n_dropped": float(self.n)}
        if self.n:
            who = f" ({', '.join(self.ids)})" if self.ids else ""
            out["dropped"] = f"{self.n} participant(s) with missing values dropped{who}"
        return out


@dataclass(frozen=True)
class PairedDetails:
    """Both paired tests of ``a - b`` (:func:`analysis.stats.paired_comparison`).

    Attributes are the Shapiro-Wilk p of the differences, the means of ``a``, ``b``
    and of the differences, their sd and median, the effects dz, Hedges g and the
    rank-biserial r, the t-test (t, df, p) and the Wilcoxon test (W, p), and
    which of the two the normality check chose.
    """

    normality_p: float
    mean_a: float
    mean_b: float
    mean_diff: float
    sd_diff: float
    median_diff: float
    dz: float
    hedges_g: float
    r_rb: float
    t: float
    t_df: float
    t_p: float
    wilcoxon_w: float
    wilcoxon_p: float
    chosen: str

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {**_head(result), "normality_test": "Shapiro-Wilk on the differences"}
        out.update(normality_p=self.normality_p, mean_a=self.mean_a, mean_b=self.mean_b)
        out.update(mean_diff=self.mean_diff, sd_diff=self.sd_diff, median_diff=self.median_diff)
        out.update(dz=self.dz, hedges_g=self.hedges_g, **_ci(result), **result.dropped.record())
        out["chosen"] = self.chosen
        if result.test == "paired t-test":
            out.update(wilcoxon_W=self.wilcoxon_w, wilcoxon_p=self.wilcoxon_p)
        else:
            out.update(t=self.t, t_p=self.t_p, t_df=self.t_df)
        out["r_rb"] = self.r_rb
        return out


@dataclass(frozen=True)
class NonInferiorityDetails:
    """A non-inferiority test (:func:`analysis.stats.non_inferiority`).

    Attributes are the margin, the direction, the means, the sd of the
    differences, the shifted effect ``(mean - margin) / sd``, the bootstrap
    interval, and the normality and Wilcoxon checks.
    """

    margin: float
    lower_is_better: bool
    mean_a: float
    mean_b: float
    mean_diff: float
    sd_diff: float
    dz_shifted: float
    boot_ci: Interval
    normality_p: float
    wilcoxon_shifted_p: float

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {**_head(result), "margin": self.margin}
        out.update(lower_is_better=self.lower_is_better, mean_a=self.mean_a, mean_b=self.mean_b)
        out.update(mean_diff=self.mean_diff, sd_diff=self.sd_diff, dz_shifted=self.dz_shifted)
        ci = result.ci
        if ci is not None:
            out.update(ci_level=ci.level, ci_low=ci.low, ci_high=ci.high)
        out.update(boot_ci_low=self.boot_ci.low, boot_ci_high=self.boot_ci.high)
        out.update(normality_p=self.normality_p, wilcoxon_shifted_p=self.wilcoxon_shifted_p)
        return {**out, **result.dropped.record()}


@dataclass(frozen=True)
class EquivalenceDetails:
    """A TOST equivalence test: both one-sided tests (:func:`analysis.stats.equivalence`)."""

    bound: float
    t_lower: float
    p_lower: float
    t_upper: float
    p_upper: float
    mean_diff: float
    sd_diff: float

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {"alpha": result.alpha, "bound": self.bound}
        out.update(t_lower=self.t_lower, p_lower=self.p_lower)
        out.update(t_upper=self.t_upper, p_upper=self.p_upper)
        out.update(mean_diff=self.mean_diff, sd_diff=self.sd_diff, **_ci(result, True))
        return {**out, **result.dropped.record()}


@dataclass(frozen=True)
class AnovaDetails:
    """A repeated-measures ANOVA's sphericity check and correction (:func:`rm_anova`).

    Attributes:
        correction: What was done, in words.
        gg_applied: Whether the Greenhouse-Geisser correction was applied.
        epsilon_gg: Greenhouse-Geisser epsilon.
        mauchly_w: Mauchly's W.
        mauchly_p: Its p-value.
        sphericity: Whether sphericity was kept.
        df_uncorrected: ``(df1, df2)`` before any correction.
        p_uncorrected: p before any correction.
        p_gg: p with the correction.
        means: Mean of each condition.
    """

    correction: str
    gg_applied: bool
    epsilon_gg: float
    mauchly_w: float
    mauchly_p: float
    sphericity: bool
    df_uncorrected: tuple[float, float]
    p_uncorrected: float
    p_gg: float
    means: Mapping[str, float]

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {"alpha": result.alpha, "correction": self.correction}
        out.update(gg_applied=self.gg_applied, epsilon_gg=self.epsilon_gg)
        out.update(mauchly_W=self.mauchly_w, mauchly_p=self.mauchly_p)
        out.update(sphericity=self.sphericity, F_df1_uncorrected=self.df_uncorrected[0])
        out.update(F_df2_uncorrected=self.df_uncorrected[1], p_uncorrected=self.p_uncorrected)
        out["p_gg"] = self.p_gg
        out.update({f"mean[{k}]": v for k, v in self.means.items()})
        return {**out, **result.dropped.record()}


@dataclass(frozen=True)
class FriedmanDetails:
    """The medians of a Friedman test's conditions (:func:`analysis.stats.friedman`)."""

    medians: Mapping[str, float]

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {"alpha": result.alpha}
        out.update({f"median[{k}]": v for k, v in self.medians.items()})
        return {**out, **result.dropped.record()}


@dataclass(frozen=True)
class PosthocDetails:
    """One pairwise Wilcoxon test of a post hoc family (:func:`posthoc_wilcoxon`)."""

    median_diff: float

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {**_head(result), "median_diff": self.median_diff}
        return {**out, **result.dropped.record()}


@dataclass(frozen=True)
class TrendDetails:
    """A linear mixed model's fit (:func:`analysis.stats.mixed_model_trend`).

    Attributes are the slope's standard error and z, the intercept, the
    variances of the random intercept and of the residual, the observations
    used and dropped, whether the fit converged and its warnings.
    """

    se: float
    z: float
    intercept: float
    group_var: float
    residual_var: float
    n_obs: int
    converged: bool
    n_rows_dropped: int
    fit_warnings: str = ""

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {**_head(result), "se": self.se, "z": self.z, **_ci(result, True)}
        out.update(intercept=self.intercept, group_var=self.group_var)
        out.update(residual_var=self.residual_var, n_obs=float(self.n_obs))
        out.update(converged=self.converged, n_rows_dropped=float(self.n_rows_dropped))
        if self.fit_warnings:
            out["fit_warnings"] = self.fit_warnings
        return out


@dataclass(frozen=True)
class Reliability:
    """Cronbach's α of a scale's items.

    Attributes:
        alpha: The coefficient (NaN when undefined).
        ci: Its confidence interval.
        n_items: Items of the scale.
    """

    alpha: float
    ci: Interval
    n_items: int


@dataclass(frozen=True)
class OneSampleDetails:
    """A one-sample Wilcoxon test, e.g. of a Likert scale (:func:`one_sample_wilcoxon`).

    Attributes:
        mu: Reference value.
        median: Median of the values.
        mean: Mean of the values.
        dz: ``mean(values - mu) / sd``.
        reliability: Cronbach's α of the scale, when the values are scale scores.
        synthetic: Whether the answers were synthetic (None when not a survey).
    """

    mu: float
    median: float
    mean: float
    dz: float
    reliability: Reliability | None = None
    synthetic: bool | None = None

    def record(self, result: TestResult) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {**_head(result), "mu": self.mu, "median": self.median}
        out.update(mean=self.mean, dz=self.dz, **result.dropped.record())
        if self.reliability is not None:
            rel = self.reliability
            out.update(cronbach_alpha=rel.alpha, alpha_ci_low=rel.ci.low)
            out.update(alpha_ci_high=rel.ci.high, n_items=float(rel.n_items))
        if self.synthetic is not None:
            out["synthetic"] = self.synthetic
            if self.synthetic:
                out["note"] = "synthetic answers: not evidence"
        return out


@dataclass(frozen=True)
class Choice:
    """How :func:`analysis.stats.repeated_measures` chose its test.

    Attributes:
        normality_p: Shapiro-Wilk p of the residuals.
        chosen: The chosen test and why, in words.
        other: The test not chosen.
    """

    normality_p: float
    chosen: str
    other: TestResult

    def record(self) -> Record:
        """The keys ``stats.json`` adds to the chosen test's ``extra``."""
        return {
            "normality_test": "Shapiro-Wilk on the residuals",
            "normality_p": self.normality_p,
            "chosen": self.chosen,
            "other_test": self.other.test,
            "other_statistic": self.other.statistic,
            "other_p": self.other.p,
            "other_report": self.other.report,
        }


def _head(result: TestResult) -> Record:
    return {"alternative": result.alternative or "two-sided", "alpha": result.alpha}


def _ci(result: TestResult, level_first: bool = False) -> Record:
    ci = result.ci
    if ci is None:
        return {}
    if level_first:
        return {"ci_level": ci.level, "ci_low": ci.low, "ci_high": ci.high}
    return {"ci_low": ci.low, "ci_high": ci.high, "ci_level": ci.level}
