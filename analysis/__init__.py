"""Analysis of sari recordings: loading, metrics, statistics, figures, reports.

No robot, no torch: a notebook opens a run quickly. The statistics (pingouin,
statsmodels) load on first use of their names, so ``analysis.load`` stays fast.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from analysis.errors import AnalysisError
from analysis.load import Run, RunFolderError, load, load_experiment
from analysis.metrics import (
    METRIC_COLUMNS,
    STEP_COLUMNS,
    MetricsError,
    effort,
    reference_times,
    trial_metrics,
    vector_columns,
)

if TYPE_CHECKING:
    from analysis.hypotheses import HypothesisResult, HypothesisSpec, effort_table, evaluate
    from analysis.power import power_analysis
    from analysis.report import power_table, write_report
    from analysis.stats import TestResult

_LAZY = {
    "HypothesisResult": "analysis.hypotheses",
    "HypothesisSpec": "analysis.hypotheses",
    "TestResult": "analysis.stats",
    "effort_table": "analysis.hypotheses",
    "evaluate": "analysis.hypotheses",
    "power_analysis": "analysis.power",
    "power_table": "analysis.report",
    "write_report": "analysis.report",
}


def __getattr__(name: str) -> Any:
    """Import the statistics names on first use."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'analysis' has no attribute {name!r}")


__all__ = [
    "AnalysisError",
    "HypothesisResult",
    "HypothesisSpec",
    "METRIC_COLUMNS",
    "MetricsError",
    "Run",
    "RunFolderError",
    "STEP_COLUMNS",
    "TestResult",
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
