"""The typed numbers of each kind of test, carried by a :class:`~analysis.stats.TestResult`.

One record per kind of test the plan runs: :class:`ContrastDetails` (the
one-sample tests of a contrast), :class:`AnovaDetails` (the repeated-measures
ANOVA) and :class:`TrendDetails` (the mixed model), plus the parts every result
has (:class:`Interval`, :class:`Dropped`). Each record writes itself as the
``"extra"`` object of ``stats.json`` (``record``), in the key order the report
has always used, from its own numbers and the fields every result has
(:class:`Tested`); this module knows nothing else of the result.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

from analysis.stats.errors import Alternative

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


class Tested(Protocol):
    """What a record reads of the result it belongs to (a :class:`~analysis.stats.TestResult`)."""

    @property
    def alpha(self) -> float:
        """Significance level the test ran with."""

    @property
    def alternative(self) -> Alternative | None:
        """The alternative hypothesis, None for an omnibus test."""

    @property
    def ci(self) -> Interval | None:
        """Confidence interval of the effect's raw value, when the test gives one."""

    @property
    def dropped(self) -> Dropped:
        """Participants dropped for a missing value."""


@dataclass(frozen=True)
class ContrastDetails:
    """Both one-sample tests of a per-participant contrast against 0.

    Attributes:
        contrast: The contrast in words, e.g. ``"sari - 0.8 bayes - 0.2 noassist"``.
        mean: Mean of the contrast over participants.
        sd: Its standard deviation.
        median: Its median.
        t: One-sample t statistic.
        t_df: Its degrees of freedom.
        t_p: Its p-value.
        wilcoxon_w: Wilcoxon signed-rank statistic (sum of the positive ranks).
        wilcoxon_p: Its p-value (exact when scipy computes it exactly).
        r_rb: Matched-pairs rank-biserial correlation (positive: contrast > 0).
        prespecified: ``"t"`` or ``"wilcoxon"``: the test that decides.
        sensitivity: Further lines, e.g. the test at other margins.
        margin_units: The margin in units of the dependent variable (mean over
            participants), NaN when there is none.
    """

    contrast: str
    mean: float
    sd: float
    median: float
    t: float
    t_df: float
    t_p: float
    wilcoxon_w: float
    wilcoxon_p: float
    r_rb: float
    prespecified: str
    sensitivity: str = ""
    margin_units: float = float("nan")

    def record(self, result: Tested) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {"alpha": result.alpha, "alternative": result.alternative or "two-sided"}
        out.update(contrast=self.contrast, mean=self.mean, sd=self.sd, median=self.median)
        ci = result.ci
        if ci is not None:
            out.update(ci_level=ci.level, ci_low=ci.low, ci_high=ci.high)
        out.update(prespecified=self.prespecified)
        if self.prespecified == "t":
            out.update(sensitivity_test="Wilcoxon signed-rank", sensitivity_p=self.wilcoxon_p)
        else:
            out.update(sensitivity_test="one-sample t-test", sensitivity_p=self.t_p)
        out.update(t=self.t, t_df=self.t_df, t_p=self.t_p)
        out.update(wilcoxon_W=self.wilcoxon_w, wilcoxon_p=self.wilcoxon_p, r_rb=self.r_rb)
        out["margin_units"] = self.margin_units
        if self.sensitivity:
            out["sensitivity"] = self.sensitivity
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

    def record(self, result: Tested) -> Record:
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

    def record(self, result: Tested) -> Record:
        """The ``extra`` of ``stats.json``."""
        out: Record = {**_head(result), "se": self.se, "z": self.z, **_ci(result, True)}
        out.update(intercept=self.intercept, group_var=self.group_var)
        out.update(residual_var=self.residual_var, n_obs=float(self.n_obs))
        out.update(converged=self.converged, n_rows_dropped=float(self.n_rows_dropped))
        if self.fit_warnings:
            out["fit_warnings"] = self.fit_warnings
        return out


def _head(result: Tested) -> Record:
    return {"alternative": result.alternative or "two-sided", "alpha": result.alpha}


def _ci(result: Tested, level_first: bool = False) -> Record:
    ci = result.ci
    if ci is None:
        return {}
    if level_first:
        return {"ci_level": ci.level, "ci_low": ci.low, "ci_high": ci.high}
    return {"ci_low": ci.low, "ci_high": ci.high, "ci_level": ci.level}
