"""What a hypothesis test is given and what it returns: the spec and the result types."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from analysis.errors import AnalysisError
from analysis.stats import StatsError, TestResult


class HypothesisError(AnalysisError, ValueError):
    """A trials or survey table lacks the columns the hypotheses need, or a bad spec."""


class MissingData(AnalysisError):
    """The run lacks the data of one hypothesis (reported, never raised to the caller)."""


@dataclass(frozen=True)
class HypothesisSpec:
    """Names of the protocol's phases and conditions, and the decision parameters.

    Attributes:
        demos_phase: Phase with the No Assist demonstrations of the known tasks.
        known_phase: Phase comparing Bayes with the learned assistant (H1).
        learn_phase: Phase with the new tasks and retraining rounds (H2).
        revisit_phase: Phase revisiting the known tasks with the final models (H3).
        noassist: Condition without assistance.
        bayes: Bayesian goal-inference condition.
        sari: The learned assistant.
        sari_task: The learned assistant trained on the task's own data.
        sari_all: The learned assistant trained on all of the participant's data.
        dv: Column of the dependent variable.
        margin: Non-inferiority margin [effort units, fraction of the No Assist time].
        alpha: Significance level of every family (after Holm correction).
        round_size: Trials per task in one retraining round.
        n_rounds: Number of retraining rounds in the learn phase.
        neutral: Neutral point of the Likert scale.
    """

    demos_phase: str = "known_demos"
    known_phase: str = "known"
    learn_phase: str = "learn"
    revisit_phase: str = "revisit"
    noassist: str = "noassist"
    bayes: str = "bayes"
    sari: str = "sari"
    sari_task: str = "sari_task"
    sari_all: str = "sari_all"
    dv: str = "effort"
    margin: float = 0.10
    alpha: float = 0.05
    round_size: int = 3
    n_rounds: int = 3
    neutral: float = 4.0

    def __post_init__(self) -> None:
        """Check the decision parameters."""
        if not (math.isfinite(self.margin) and self.margin > 0):
            raise HypothesisError(f"HypothesisSpec: margin must be positive, got {self.margin}")
        if not 0.0 < self.alpha < 1.0:
            raise HypothesisError(f"HypothesisSpec: alpha must lie in (0, 1), got {self.alpha}")
        if self.round_size < 1 or self.n_rounds < 2:
            raise HypothesisError(
                "HypothesisSpec: need round_size >= 1 and n_rounds >= 2, got "
                f"{self.round_size} and {self.n_rounds}"
            )


@dataclass(frozen=True)
class HypothesisResult:
    """The verdict on one hypothesis.

    Attributes:
        hypothesis: ``"H1"``, ``"H2"``, ``"H3"`` or ``"Likert"``.
        claim: The claim and its decision rule, in words.
        supported: Whether the decision rule holds on this run.
        tests: The family of tests, Holm-corrected.
        summary: One paragraph with the numbers (or what data are missing).
    """

    hypothesis: str
    claim: str
    supported: bool
    tests: list[TestResult] = field(default_factory=list)
    summary: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON-safe types."""
        return {
            "hypothesis": self.hypothesis,
            "supported": bool(self.supported),
            "claim": self.claim,
            "summary": self.summary,
            "tests": [t.to_dict() for t in self.tests],
        }


def significant(test: TestResult, alpha: float) -> bool:
    """Whether the Holm-corrected p of ``test`` is below ``alpha`` (False before the correction)."""
    return test.p_corrected is not None and bool(test.p_corrected < alpha)


def guard(name: str, claim: str, run: Callable[[], HypothesisResult]) -> HypothesisResult:
    """Run one hypothesis; missing or untestable data give an unsupported result."""
    try:
        return run()
    except (MissingData, StatsError) as err:
        return HypothesisResult(name, claim, False, [], f"Not tested: {err}.")
