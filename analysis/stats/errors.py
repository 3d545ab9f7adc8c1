"""Errors of the statistical tests, and the limits every test shares."""

from __future__ import annotations

from typing import Literal

from analysis.errors import AnalysisError

Alternative = Literal["two-sided", "less", "greater"]
"""Alternative hypothesis of a test of ``a - b``."""
Correction = Literal["auto", "always", "never"]
"""When :func:`analysis.stats.rm_anova` applies the Greenhouse-Geisser correction."""

MIN_PARTICIPANTS = 3
"""Fewest complete participants any test accepts."""
ALTERNATIVES: tuple[str, ...] = ("two-sided", "less", "greater")
"""Every :data:`Alternative`."""


class StatsError(AnalysisError, ValueError):
    """Data or arguments a test cannot use (wrong shape, unknown column, bad option)."""


class InsufficientDataError(StatsError):
    """Fewer complete participants (or conditions) than the test needs."""


class DegenerateDataError(StatsError):
    """The data leave the test undefined, e.g. every paired difference is the same."""


class ConvergenceError(StatsError):
    """A model fit did not converge or failed numerically (e.g. a singular matrix)."""
