"""Statistical tests of the user study, one :class:`TestResult` per test (DESIGN §10).

Every test the registered plan can name is here: the one-sample tests of a
per-participant contrast (every decision test), the repeated-measures ANOVA and
the mixed-model trend of the learning hypothesis, the Holm correction, and the
questionnaire helpers. Each returns a :class:`TestResult`: the statistic, its
degrees of freedom, the p-value, an effect size, typed details, a verdict in
words and the APA-style string a paper prints. The tests themselves come from
`scipy`, `pingouin` and `statsmodels`; this package validates the input and
words the result.

- :mod:`~analysis.stats.errors`: the errors and shared limits.
- :mod:`~analysis.stats.results`: :class:`TestResult`, what every test returns.
- :mod:`~analysis.stats.details`: the numbers particular to each kind of test.
- :mod:`~analysis.stats.checks`: input checks, listwise drops, wide and long tables.
- :mod:`~analysis.stats.contrast`: one-sample tests of a per-participant contrast (every
  decision test of the plan).
- :mod:`~analysis.stats.omnibus`: the repeated-measures ANOVA.
- :mod:`~analysis.stats.multiple`: the Holm correction of a family of tests.
- :mod:`~analysis.stats.trend`: the mixed-model trend, per-participant slopes.
- :mod:`~analysis.stats.survey`: Likert differences from the neutral point, Cronbach's α.
- :mod:`~analysis.stats.wording`: the sentences (APA numbers, verdicts).
- :mod:`~analysis.stats.binomial`: Wilson and Clopper-Pearson intervals of a proportion.
"""

from __future__ import annotations

from analysis.stats.contrast import CONTRAST_TESTS, contrast_test
from analysis.stats.details import AnovaDetails, ContrastDetails, Dropped, Interval, TrendDetails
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
from analysis.stats.multiple import holm
from analysis.stats.omnibus import rm_anova
from analysis.stats.results import Details, TestResult
from analysis.stats.survey import cronbach_alpha, likert_differences
from analysis.stats.trend import mixed_model_trend, participant_slopes
from analysis.stats.wording import apa_report, format_p

__all__ = [
    "ALTERNATIVES",
    "CONTRAST_TESTS",
    "MIN_PARTICIPANTS",
    "Alternative",
    "AnovaDetails",
    "ContrastDetails",
    "ConvergenceError",
    "Correction",
    "DegenerateDataError",
    "Details",
    "Dropped",
    "InsufficientDataError",
    "Interval",
    "StatsError",
    "TestResult",
    "TrendDetails",
    "apa_report",
    "contrast_test",
    "cronbach_alpha",
    "format_p",
    "holm",
    "likert_differences",
    "mixed_model_trend",
    "participant_slopes",
    "rm_anova",
]
