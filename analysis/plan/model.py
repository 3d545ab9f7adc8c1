"""The plan's vocabularies and small values: margins, magnitudes, success criteria, rounds.

A plan is registered with the protocol (its ``analysis:`` section) before any
data exist (DESIGN §7). Its parts are frozen dataclasses that check themselves
in ``__post_init__`` and raise :class:`PlanError` with the key path below the
value that is wrong; the builder (:mod:`analysis.plan.build`) prefixes the path
from the plan's top. The decision rules built from these values are in
:mod:`analysis.plan.decisions`, the hypothesis and the plan in
:mod:`analysis.plan.hypothesis`.

This module uses the standard library only: :mod:`study.protocol` validates a
protocol's ``analysis:`` section into these types without loading pandas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from analysis.errors import AnalysisError

TESTS: tuple[str, ...] = ("t", "wilcoxon")
"""Pre-specified tests: the one-sample t-test or the Wilcoxon signed-rank test of a contrast."""

SIDEDNESS: tuple[str, ...] = ("one-sided", "two-sided")
"""Sidedness of every test of a hypothesis (one-sided: in the claimed direction)."""

MARGIN_KINDS: tuple[str, ...] = ("share", "ratio", "absolute")
"""Kinds of non-inferiority margin (see :class:`Margin`)."""

CORRECTIONS: tuple[str, ...] = ("holm", "none")
"""Multiplicity corrections over the decision tests of one hypothesis."""

TRENDS: tuple[str, ...] = ("slopes", "random_slope")
"""H2's improvement test: per-participant slopes, or a random-slope mixed model."""


class PlanError(AnalysisError, ValueError):
    """An invalid analysis plan.

    Attributes:
        reason: What is wrong, with the valid choices where there are any.
        path: Keys from the plan's top to the offending value.
    """

    def __init__(self, reason: str, *path: str | int) -> None:
        where = ".".join(str(p) for p in path)
        super().__init__(f"{where}: {reason}" if where else reason)
        self.reason, self.path = reason, path


def one_of(key: str, value: str, known: tuple[str, ...]) -> None:
    """Raise :class:`PlanError` at ``key`` unless ``value`` is one of ``known``."""
    if value not in known:
        raise PlanError(f"unknown {key} {value!r} (known: {', '.join(known)})", key)


def _reason(text: str) -> None:
    if not text.strip():
        raise PlanError("the reason must not be empty", "reason")


@dataclass(frozen=True)
class Margin:
    """How much worse a new condition may be and still count as "no worse".

    Kinds (``new``, ``ref``, ``na``: a participant's mean in the new, reference
    and No Assist condition; lower is better):

    - ``share``: the new condition keeps at least ``1 - value`` of the reference's
      benefit over No Assist, ``na - new > (1 - value)(na - ref)``; tested on the
      contrast ``new - (1 - value) ref - value na < 0``.
    - ``ratio``: the new condition's mean is below ``value`` times the reference's
      (``value > 1``); tested on the contrast ``new - value ref < 0``.
    - ``absolute``: ``new - ref < value`` [units of the dependent variable].

    Attributes:
        kind: One of :data:`MARGIN_KINDS`.
        value: The share (0, 1), the ratio (> 1) or the absolute margin (> 0).
        reason: Why this margin, in words (printed in the report).
    """

    kind: str
    value: float
    reason: str

    def check(self, *path: str | int) -> None:
        """Raise :class:`PlanError` at ``path`` for an unknown kind, a value outside its range.

        The rules that hold a margin call it; a margin alone is not checked, so the
        sensitivity lines can try other values of its kind.
        """
        if self.kind not in MARGIN_KINDS:
            known = ", ".join(MARGIN_KINDS)
            raise PlanError(f"unknown kind {self.kind!r} (known: {known})", *path, "kind")
        v = self.value
        ok = math.isfinite(v) and (
            (self.kind == "share" and 0.0 < v < 1.0)
            or (self.kind == "ratio" and v > 1.0)
            or (self.kind == "absolute" and v > 0.0)
        )
        if not ok:
            expected = {"share": "in (0, 1)", "ratio": "above 1", "absolute": "above 0"}[self.kind]
            raise PlanError(f"a {self.kind} margin must lie {expected}, got {v}", *path, "value")
        if not self.reason.strip():
            raise PlanError("the reason must not be empty", *path, "reason")

    def describe(self) -> str:
        """The margin in words."""
        if self.kind == "share":
            return f"keeps at least {1 - self.value:.0%} of the reference's benefit over No Assist"
        if self.kind == "ratio":
            return f"at most {self.value - 1:.0%} more than the reference (ratio {self.value:g})"
        return f"at most {self.value:g} above the reference"

    def weights(self) -> tuple[float, float, float]:
        """Weights ``(w_new, w_ref, w_na)`` and the contrast is ``w · (new, ref, na) - offset``."""
        if self.kind == "share":
            return 1.0, -(1.0 - self.value), -self.value
        if self.kind == "ratio":
            return 1.0, -self.value, 0.0
        return 1.0, -1.0, 0.0

    def offset(self) -> float:
        """The constant subtracted from the contrast (the absolute margin, else 0)."""
        return self.value if self.kind == "absolute" else 0.0

    def with_value(self, value: float) -> Margin:
        """The same kind of margin at another value (for the sensitivity line)."""
        return Margin(self.kind, float(value), self.reason)


@dataclass(frozen=True)
class Magnitude:
    """The magnitude criterion: how far below No Assist the assisted condition must be.

    Attributes:
        min_reduction: The estimated share by which the assisted condition's mean
            lies below No Assist must reach this, in [0, 1) (0: significance alone
            decides).
        reason: Why this magnitude.
    """

    min_reduction: float = 0.0
    reason: str = ""

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for a reduction outside [0, 1)."""
        if not (math.isfinite(self.min_reduction) and 0.0 <= self.min_reduction < 1.0):
            raise PlanError(f"must lie in [0, 1), got {self.min_reduction}", "min_reduction")


@dataclass(frozen=True)
class SuccessCriterion:
    """The co-primary success criterion of a hypothesis.

    Attributes:
        margin: The assisted condition's success rate may lie at most this far below
            its comparator's (the reference; H2: No Assist), by the lower bound of the
            difference, in (0, 1).
        reason: Why this margin.
    """

    margin: float
    reason: str

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for a margin outside (0, 1) or no reason."""
        if not (math.isfinite(self.margin) and 0.0 < self.margin < 1.0):
            raise PlanError(f"must lie in (0, 1), got {self.margin}", "margin")
        _reason(self.reason)


@dataclass(frozen=True)
class Rounds:
    """H2's retraining rounds.

    Attributes:
        size: Repetitions per task in one retraining round (>= 1).
        count: Retraining rounds (>= 2).
    """

    size: int = 3
    count: int = 3

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for fewer than one repetition or two rounds."""
        if self.size < 1 or self.count < 2:
            raise PlanError(
                f"need round_size >= 1 and n_rounds >= 2, got {self.size} and {self.count}"
            )


@dataclass(frozen=True)
class ReturnBar:
    """The return bar the variants section holds each learning condition's first round to.

    Descriptive, not a decision rule: the report states per assistant variant whether
    its round-1 effort ratio to No Assist and its round-1 success rate meet it.

    Attributes:
        ratio: Round-1 effort at most this many times No Assist's (> 0).
        success: Round-1 success rate on the new tasks at least this, in [0, 1].
    """

    ratio: float = 1.1
    success: float = 0.95

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for a value out of range."""
        if not (math.isfinite(self.ratio) and self.ratio > 0.0):
            raise PlanError(f"must be above 0, got {self.ratio}", "ratio")
        if not (math.isfinite(self.success) and 0.0 <= self.success <= 1.0):
            raise PlanError(f"must lie in [0, 1], got {self.success}", "success")
