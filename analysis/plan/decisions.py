"""The decision rules a hypothesis can register, one frozen dataclass per kind.

- :class:`NoninferiorityRule` (H1, H3): the new condition is no worse than a
  reference by a margin (and by a second one, ``also``, when set), and both are
  below No Assist.
- :class:`LearningRule` (H2): no harm on the first encounter with a task (round 1
  non-inferior to No Assist), improvement over rounds, the last round below No
  Assist.
- :class:`LikertRule`: every survey scale above the neutral answer.

Each checks its own values in ``__post_init__``; :data:`DECISIONS` maps the
protocol's ``rule:`` word to its class. What a rule says in words is
:func:`analysis.plan.rules.decision_rule`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

from analysis.plan.model import (
    TRENDS,
    Magnitude,
    Margin,
    PlanError,
    Rounds,
    SuccessCriterion,
    one_of,
)


def _check_margins(margin: Margin, values: tuple[float, ...]) -> None:
    margin.check("margin")
    for i, value in enumerate(values):
        margin.with_value(value).check("sensitivity", i)


@dataclass(frozen=True)
class NoninferiorityRule:
    """New no worse than a reference (by a margin), both below No Assist.

    Attributes:
        margin: Non-inferiority margin of the new condition against the reference.
        sensitivity: Other margin values reported alongside (same kind).
        magnitude: How far below No Assist the new condition must be.
        success: The co-primary success criterion; None: none.
        also: A second non-inferiority margin the new condition must pass too, e.g.
            a ratio to the reference beside a share of its benefit, so a reference
            that helps a lot cannot be trailed by a large factor; None: none.
    """

    kind: ClassVar[str] = "noninferiority"

    margin: Margin
    sensitivity: tuple[float, ...] = ()
    magnitude: Magnitude = Magnitude()
    success: SuccessCriterion | None = None
    also: Margin | None = None

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for a margin or sensitivity value outside its range."""
        _check_margins(self.margin, self.sensitivity)
        if self.also is not None:
            self.also.check("also")


@dataclass(frozen=True)
class LearningRule:
    """H2: no harm at round 1, improvement over rounds, the last round below No Assist.

    Attributes:
        margin: Round 1 against No Assist (a ratio or absolute margin: a share of
            No Assist's benefit over itself is 0).
        sensitivity: Other margin values reported alongside (same kind).
        magnitude: How far below No Assist the last round must be.
        success: The co-primary success criterion; None: none.
        trend: The improvement test, one of :data:`~analysis.plan.model.TRENDS`.
        rounds: The retraining rounds.
    """

    kind: ClassVar[str] = "learning"

    margin: Margin
    sensitivity: tuple[float, ...] = ()
    magnitude: Magnitude = Magnitude()
    success: SuccessCriterion | None = None
    trend: str = "slopes"
    rounds: Rounds = Rounds()

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for a share margin, an unknown trend, a bad sensitivity."""
        if self.margin.kind == "share":
            raise PlanError(
                "a learning hypothesis compares round 1 with No Assist itself: use a ratio "
                "or absolute margin, a share of No Assist's benefit over itself is 0",
                "margin",
                "kind",
            )
        _check_margins(self.margin, self.sensitivity)
        one_of("trend", self.trend, TRENDS)


@dataclass(frozen=True)
class LikertRule:
    """Every survey scale (participant mean of its items) above the neutral answer.

    Attributes:
        neutral: The neutral point of the scale.
    """

    kind: ClassVar[str] = "likert"

    neutral: float = 4.0

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` for a neutral point that is not finite."""
        if not math.isfinite(self.neutral):
            raise PlanError(f"expected a finite number, got {self.neutral!r}", "neutral")


Decision = NoninferiorityRule | LearningRule | LikertRule
"""Any decision rule."""

DECISIONS: Mapping[str, type[Decision]] = {
    rule.kind: rule for rule in (NoninferiorityRule, LearningRule, LikertRule)
}
"""Every decision rule's class by its ``rule:`` word."""

RULES: tuple[str, ...] = tuple(DECISIONS)
"""Kinds of decision rule: H1/H3 (no worse than a reference and below No Assist), H2, Likert."""
