"""Statistical tests of the user study, one :class:`TestResult` per test (DESIGN §10).

Every test takes either paired arrays (one value per participant and
condition, aligned by position) or a long-format table (one row per participant
and condition) and returns a :class:`TestResult`: the statistic, its degrees of
freedom, the p-value, an effect size, typed details, a verdict in words and the
APA-style string a paper prints. The tests themselves come from `pingouin` and
`statsmodels`; this package chooses between them, validates the input and words
the result.

- :mod:`~analysis.stats.errors`: the errors and shared limits.
- :mod:`~analysis.stats.results`, :mod:`~analysis.stats.details`: the result types.
- :mod:`~analysis.stats.checks`: input checks, listwise drops, wide and long tables.
- :mod:`~analysis.stats.paired`: t-test or Wilcoxon of two conditions.
- :mod:`~analysis.stats.contrast`, :mod:`~analysis.stats.contrast_details`: one-sample
  tests of a per-participant contrast (every decision test of the plan).
- :mod:`~analysis.stats.tost`: non-inferiority and equivalence.
- :mod:`~analysis.stats.omnibus`: repeated-measures ANOVA, Friedman, the choice.
- :mod:`~analysis.stats.posthoc`: the Holm correction, pairwise post hoc tests.
- :mod:`~analysis.stats.trend`: the mixed-model trend, per-participant slopes.
- :mod:`~analysis.stats.survey`: Likert differences, one-sample Wilcoxon, Cronbach's α.
- :mod:`~analysis.stats.wording`: the sentences (APA numbers, verdicts).
- :mod:`~analysis.stats.binomial`: Wilson and Clopper-Pearson intervals of a proportion.
"""

from __future__ import annotations

from analysis.stats.contrast import CONTRAST_TESTS, contrast_test
from analysis.stats.contrast_details import ContrastDetails
from analysis.stats.details import (
    AnovaDetails,
    Choice,
    Dropped,
    EquivalenceDetails,
    FriedmanDetails,
    Interval,
    NonInferiorityDetails,
    OneSampleDetails,
    PairedDetails,
    PosthocDetails,
    Reliability,
    TrendDetails,
)
from analysis.stats.errors import (
    ALTERNATIVES,
    MIN_PARTICIPANTS,
    Alternative,
    ConvergenceError,
    Correction,
    DegenerateDataError,
    InsufficientDataError,
    StatsError,
)
from analysis.stats.omnibus import friedman, repeated_measures, rm_anova
from analysis.stats.paired import paired_comparison
from analysis.stats.posthoc import holm, posthoc_wilcoxon
from analysis.stats.results import Details, TestResult
from analysis.stats.survey import cronbach_alpha, likert_differences, one_sample_wilcoxon
from analysis.stats.tost import equivalence, non_inferiority
from analysis.stats.trend import mixed_model_trend, participant_slopes
from analysis.stats.wording import apa_report, format_p

__all__ = [
    "ALTERNATIVES",
    "CONTRAST_TESTS",
    "MIN_PARTICIPANTS",
    "Alternative",
    "AnovaDetails",
    "Choice",
    "ContrastDetails",
    "ConvergenceError",
    "Correction",
    "DegenerateDataError",
    "Details",
    "Dropped",
    "EquivalenceDetails",
    "FriedmanDetails",
    "InsufficientDataError",
    "Interval",
    "NonInferiorityDetails",
    "OneSampleDetails",
    "PairedDetails",
    "PosthocDetails",
    "Reliability",
    "StatsError",
    "TestResult",
    "TrendDetails",
    "apa_report",
    "contrast_test",
    "cronbach_alpha",
    "equivalence",
    "format_p",
    "friedman",
    "holm",
    "likert_differences",
    "mixed_model_trend",
    "non_inferiority",
    "one_sample_wilcoxon",
    "paired_comparison",
    "participant_slopes",
    "posthoc_wilcoxon",
    "repeated_measures",
    "rm_anova",
]
