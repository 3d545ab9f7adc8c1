"""Exceptions raised by the analysis package."""

from __future__ import annotations


class AnalysisError(Exception):
    """Root of every error raised by :mod:`analysis`."""
