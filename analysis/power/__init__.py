"""Power: what the observed effects say about the participants a study needs.

- :mod:`~analysis.power.closed_form`: each single test's closed-form power and
  sample size (:func:`power_analysis`), with floors flagged.
- :mod:`~analysis.power.rules`: the power of each hypothesis' whole decision
  rule (every test, the correction, all must pass, the magnitude criterion) by
  resampling the observed participants (:func:`rule_power`).
- :mod:`analysis.stats.binomial`: confidence intervals of a proportion (Wilson,
  Clopper-Pearson).
- :mod:`~analysis.power.simulated`: power from whole simulated studies
  (``sari power --simulate``, ``sari sweep``): the verdict table with intervals
  (:func:`verdict_table`) and the smallest n reaching a target (:func:`smallest_n`).
- :mod:`~analysis.power.precision`: when a simulated power study sized by its
  precision has run enough studies at a point and n (:func:`stopping`, the
  interval's :func:`half_width`).
"""

from __future__ import annotations

from analysis.power.closed_form import (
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
from analysis.power.precision import Stop, counted, half_width, round_ends, stopping
from analysis.power.rules import N_GRID, RULE_COLUMNS, rule_power, simulate
from analysis.power.simulated import (
    COUNT_COLUMNS,
    SMALLEST_COLUMNS,
    TABLE_COLUMNS,
    SimulatedPowerError,
    first_settled,
    smallest_n,
    verdict_table,
)
from analysis.stats.binomial import (
    METHODS,
    BinomialError,
    clopper_pearson_interval,
    proportion_interval,
    wilson_interval,
)

__all__ = [
    "COLUMNS",
    "COUNT_COLUMNS",
    "METHODS",
    "N_GRID",
    "N_MAX",
    "N_MIN",
    "RULE_COLUMNS",
    "SMALLEST_COLUMNS",
    "TABLE_COLUMNS",
    "WILCOXON_ARE",
    "BinomialError",
    "PowerError",
    "SimulatedPowerError",
    "Stop",
    "clopper_pearson_interval",
    "counted",
    "f_power",
    "first_settled",
    "half_width",
    "power_analysis",
    "proportion_interval",
    "round_ends",
    "rule_power",
    "simulate",
    "smallest_n",
    "stopping",
    "t_power",
    "t_sample_size",
    "verdict_table",
    "wilcoxon_min_n",
    "wilson_interval",
]
