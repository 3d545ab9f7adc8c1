"""What a hypothesis evaluation returns: :class:`HypothesisResult` and its four verdicts."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from analysis.errors import AnalysisError
from analysis.stats import StatsError, TestResult

VERDICTS: tuple[str, ...] = ("supported", "not supported", "not evaluable", "not evidence")
"""The verdicts: the rule holds; it does not; it cannot be decided on these data (too few
complete participants, a model that did not converge, data missing); the data are not
evidence (synthetic answers)."""


class HypothesisError(AnalysisError, ValueError):
    """A trials or survey table lacks the columns the hypotheses need."""


class NotEvaluable(AnalysisError):
    """The run cannot decide one hypothesis (its verdict then, never raised to the caller)."""


MissingData = NotEvaluable
"""The run lacks the data of one hypothesis: one reason for "not evaluable"."""


@dataclass(frozen=True)
class HypothesisResult:
    """The verdict on one hypothesis.

    Attributes:
        hypothesis: ``"H1"``, ``"H2"``, ``"H3"`` or ``"Likert"``.
        claim: The claim and its decision rule, in words (from the plan).
        verdict: One of :data:`VERDICTS`.
        tests: The decision tests, corrected as the plan says.
        summary: One paragraph with the numbers, or why the hypothesis was not evaluable.
        sensitivity: Tests reported alongside that do not decide (the other test,
            other models, the omnibus test).
        reason: Why the verdict is "not evaluable" or "not evidence" (empty otherwise).
        checks: Named criteria besides the tests (magnitude, convergence), each a
            mapping with ``criterion``, ``value``, ``required`` and ``met``.
    """

    hypothesis: str
    claim: str
    verdict: str
    tests: list[TestResult] = field(default_factory=list)
    summary: str = ""
    sensitivity: list[TestResult] = field(default_factory=list)
    reason: str = ""
    checks: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        """Check the verdict."""
        if self.verdict not in VERDICTS:
            raise HypothesisError(
                f"unknown verdict {self.verdict!r} (known: {', '.join(VERDICTS)})"
            )

    @property
    def supported(self) -> bool:
        """True only for the verdict "supported"."""
        return self.verdict == "supported"

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON-safe types."""
        return {
            "hypothesis": self.hypothesis,
            "supported": self.supported,
            "verdict": self.verdict,
            "reason": self.reason,
            "claim": self.claim,
            "summary": self.summary,
            "tests": [t.to_dict() for t in self.tests],
            "sensitivity": [t.to_dict() for t in self.sensitivity],
            "checks": list(self.checks),
        }


def significant(test: TestResult, alpha: float) -> bool:
    """Whether the corrected p of ``test`` (the raw one without correction) is below ``alpha``."""
    p = test.p if test.p_corrected is None else test.p_corrected
    return bool(p < alpha)


def guard(name: str, claim: str, run: Callable[[], HypothesisResult]) -> HypothesisResult:
    """Run one hypothesis; data it cannot decide give a "not evaluable" result saying why."""
    try:
        return run()
    except (NotEvaluable, StatsError) as err:
        reason = str(err)
        return HypothesisResult(
            name, claim, "not evaluable", [], f"{name} not evaluable: {reason}.", reason=reason
        )
