"""The numbers of a contrast test (:func:`analysis.stats.contrast_test`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from analysis.stats.details import Record

if TYPE_CHECKING:
    from analysis.stats.results import TestResult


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

    def record(self, result: TestResult) -> Record:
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
