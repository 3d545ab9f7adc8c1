"""Analysis of sari recordings: the schema, loading, metrics, statistics, figures, reports.

- :mod:`analysis.schema`: the recording schema (step, trial and survey columns).
- :mod:`analysis.load`: a run folder as tables, metrics computed on read.
- :mod:`analysis.metrics`: the per-trial metrics (DESIGN §9).
- :mod:`analysis.stats`: the statistical tests, typed results.
- :mod:`analysis.plan`: the registered analysis plan (light: no pandas).
- :mod:`analysis.hypotheses`: the plan's hypotheses (H1-H3, Likert) on one run.
- :mod:`analysis.power`: the sample sizes the observed effects need.
- :mod:`analysis.figures`: experiment and study figures.
- :mod:`analysis.report`: ``sari report``'s ``stats.json`` and ``index.html``.

No robot, no torch: a notebook opens a run quickly. Every name loads on first
use, so ``import analysis.schema`` (which any package may do) stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from analysis.errors import AnalysisError
from analysis.lazy import lazy_names

if TYPE_CHECKING:
    from analysis.hypotheses import HypothesisResult, effort_table, evaluate
    from analysis.load import Run, RunFolderError, load, load_experiment
    from analysis.metrics import (
        METRIC_COLUMNS,
        MetricsError,
        effort,
        reference_times,
        trial_metrics,
    )
    from analysis.plan import AnalysisPlan, default_plan
    from analysis.power import power_analysis
    from analysis.report import power_table, write_report
    from analysis.schema import STEP_COLUMNS, vector_columns
    from analysis.stats import TestResult

_LAZY = {
    "METRIC_COLUMNS": "analysis.metrics",
    "MetricsError": "analysis.metrics",
    "Run": "analysis.load",
    "RunFolderError": "analysis.load",
    "STEP_COLUMNS": "analysis.schema",
    "effort": "analysis.metrics",
    "load": "analysis.load",
    "load_experiment": "analysis.load",
    "reference_times": "analysis.metrics",
    "trial_metrics": "analysis.metrics",
    "vector_columns": "analysis.schema",
    "HypothesisResult": "analysis.hypotheses",
    "AnalysisPlan": "analysis.plan",
    "default_plan": "analysis.plan",
    "TestResult": "analysis.stats",
    "effort_table": "analysis.hypotheses",
    "evaluate": "analysis.hypotheses",
    "power_analysis": "analysis.power",
    "power_table": "analysis.report",
    "write_report": "analysis.report",
}


__getattr__ = lazy_names(__name__, _LAZY)


__all__ = [
    "METRIC_COLUMNS",
    "STEP_COLUMNS",
    "AnalysisError",
    "AnalysisPlan",
    "HypothesisResult",
    "MetricsError",
    "Run",
    "RunFolderError",
    "TestResult",
    "default_plan",
    "effort",
    "effort_table",
    "evaluate",
    "load",
    "load_experiment",
    "power_analysis",
    "power_table",
    "reference_times",
    "trial_metrics",
    "vector_columns",
    "write_report",
]
