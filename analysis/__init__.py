"""Analysis of sari recordings: metrics, statistics, figures (no robot, no torch)."""

from analysis.errors import AnalysisError
from analysis.metrics import (
    METRIC_COLUMNS,
    STEP_COLUMNS,
    MetricsError,
    effort,
    reference_times,
    trial_metrics,
    vector_columns,
)

__all__ = [
    "AnalysisError",
    "METRIC_COLUMNS",
    "MetricsError",
    "STEP_COLUMNS",
    "effort",
    "reference_times",
    "trial_metrics",
    "vector_columns",
]
