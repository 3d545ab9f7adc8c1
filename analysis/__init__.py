"""Analysis of sari recordings: metrics, statistics, figures (no robot, no torch)."""

from analysis.errors import AnalysisError

__all__ = ["AnalysisError"]
