"""Power: what the observed effects say about the participants a study needs.

- :mod:`~analysis.power.per_test`: each single test's closed-form power and
  sample size (:func:`power_analysis`), with floors flagged.
- :mod:`~analysis.power.rules`: the power of each hypothesis' whole decision
  rule (every test, the correction, all must pass, the magnitude criterion) by
  resampling the observed participants (:func:`rule_power`).
"""

from __future__ import annotations

from analysis.power.per_test import (
    COLUMNS,
    N_MAX,
    N_MIN,
    WILCOXON_ARE,
    PowerError,
    f_power,
    power_analysis,
    t_power,
    t_sample_size,
    wilcoxon_min_n,
)
from analysis.power.rules import N_GRID, RULE_COLUMNS, rule_power, simulate

__all__ = [
    "COLUMNS",
    "N_GRID",
    "N_MAX",
    "N_MIN",
    "RULE_COLUMNS",
    "WILCOXON_ARE",
    "PowerError",
    "f_power",
    "power_analysis",
    "rule_power",
    "simulate",
    "t_power",
    "t_sample_size",
    "wilcoxon_min_n",
]
