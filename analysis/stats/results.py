"""What a statistical test returns: :class:`TestResult`.

Every field is typed: the common ones (alpha, alternative, confidence interval,
phase and conditions compared, participants dropped) on :class:`TestResult`, the
numbers particular to one kind of test in its ``details`` record (see
:mod:`analysis.stats.details`). ``to_dict`` writes them for ``stats.json``, the
details under ``"extra"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from analysis.stats.details import (
    AnovaDetails,
    ContrastDetails,
    Dropped,
    Interval,
    Record,
    TrendDetails,
)
from analysis.stats.errors import Alternative

Details = ContrastDetails | AnovaDetails | TrendDetails
"""The details record of each kind of test."""


@dataclass(frozen=True)
class TestResult:
    """The outcome of one statistical test.

    Attributes:
        test: Name of the test, e.g. ``"one-sample t-test"`` or ``"linear mixed model"``.
        comparison: What was compared, in words.
        statistic: Test statistic (t, W, F, z).
        df: Degrees of freedom, ``(df,)`` for t, ``(df1, df2)`` for F
            (Greenhouse-Geisser corrected when the correction was applied), None for
            rank and z statistics.
        p: p-value of the test (one-sided when the test is).
        p_corrected: Holm-corrected p-value within the test's family, None until
            :func:`analysis.stats.holm` ran.
        effect: Name of the effect size (``"dz"``, ``"eta_p2"``, ``"r_rb"``...).
        effect_size: Value of the effect size.
        n: Number of participants in the test (complete pairs).
        verdict: One sentence in words.
        report: The result as a paper prints it (APA style).
        alpha: Significance level the test ran with.
        alternative: ``"two-sided"``, ``"less"`` or ``"greater"``; None for an
            omnibus test.
        ci: Confidence interval of the effect's raw value (mean difference, slope),
            when the test gives one.
        details: The numbers particular to this kind of test.
        dropped: Participants dropped for a missing value.
        phase: Phase of the data tested (of ``conditions[0]``), when known.
        conditions: The two conditions compared, ``(a, b)``, when the test compares two.
        reference_phase: Phase of ``conditions[1]`` when it differs from ``phase``.
    """

    __test__ = False  # not a pytest test class, despite its name

    test: str
    comparison: str
    statistic: float
    df: tuple[float, ...] | None
    p: float
    p_corrected: float | None
    effect: str
    effect_size: float
    n: int
    verdict: str
    report: str
    alpha: float = 0.05
    alternative: Alternative | None = None
    ci: Interval | None = None
    details: Details | None = None
    dropped: Dropped = field(default_factory=Dropped)
    phase: str | None = None
    conditions: tuple[str, str] | None = None
    reference_phase: str | None = None

    def __post_init__(self) -> None:
        """Store plain Python numbers."""
        object.__setattr__(self, "statistic", float(self.statistic))
        object.__setattr__(self, "p", float(self.p))
        object.__setattr__(self, "effect_size", float(self.effect_size))
        object.__setattr__(self, "n", int(self.n))
        object.__setattr__(self, "alpha", float(self.alpha))
        if self.df is not None:
            object.__setattr__(self, "df", tuple(float(d) for d in self.df))
        if self.p_corrected is not None:
            object.__setattr__(self, "p_corrected", float(self.p_corrected))

    @property
    def same_phase(self) -> bool:
        """Whether both compared conditions come from one phase."""
        return self.reference_phase is None or self.reference_phase == self.phase

    def significant(self, alpha: float | None = None) -> bool:
        """Whether the test rejects its null hypothesis.

        Args:
            alpha: Significance level; by default the one the test ran with.

        Returns:
            True if the Holm-corrected p-value (the raw one before
            :func:`analysis.stats.holm`) is below ``alpha``.
        """
        level = self.alpha if alpha is None else alpha
        p = self.p if self.p_corrected is None else self.p_corrected
        return bool(p < level)

    def extra(self) -> Record:
        """The details as ``stats.json`` writes them under ``"extra"``."""
        return {} if self.details is None else self.details.record(self)

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON-safe types (NaN and infinities become None)."""
        return {
            "test": self.test,
            "comparison": self.comparison,
            "statistic": json_safe(self.statistic),
            "df": json_safe(self.df),
            "p": json_safe(self.p),
            "p_corrected": json_safe(self.p_corrected),
            "effect": self.effect,
            "effect_size": json_safe(self.effect_size),
            "n": self.n,
            "verdict": self.verdict,
            "report": self.report,
            "extra": json_safe(self.extra()),
        }


def json_safe(value: Any) -> Any:
    """``value`` as plain JSON types: numpy numbers as Python ones, non-finite as None."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, tuple | list | np.ndarray):
        return [json_safe(v) for v in value]
    return str(value)
