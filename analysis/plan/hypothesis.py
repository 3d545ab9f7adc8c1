"""One hypothesis' registered analysis, and the plan of all of them (DESIGN §7).

Per hypothesis the plan names the phase(s) and conditions, the dependent
variable, the pre-specified test (the other test is reported as a sensitivity
analysis), the sidedness and α, the multiplicity correction, the minimum number
of complete participants, and its decision rule (:mod:`analysis.plan.decisions`:
the margins, the magnitude the paper's "meaningful help" needs, the success
criterion, the rounds). The words of the rule are generated from these fields
(:mod:`analysis.plan.rules`), so the text cannot disagree with what is computed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TypeVar

from analysis.plan.decisions import Decision, LikertRule, NoninferiorityRule
from analysis.plan.model import (
    CORRECTIONS,
    SIDEDNESS,
    TESTS,
    Magnitude,
    PlanError,
    ReturnBar,
    SuccessCriterion,
    one_of,
)

R = TypeVar("R", bound=Decision)


def _in(*key: str) -> dict[str, tuple[str, ...]]:
    """A field's place in the protocol's mapping, when it is not its own name at the top."""
    return {"key": key}


@dataclass(frozen=True)
class HypothesisPlan:
    """The registered analysis of one hypothesis.

    Attributes:
        name: ``"H1"``, ``"H2"``, ``"H3"``, ``"Likert"``...
        decision: The decision rule and its values (its kind is :attr:`rule`).
        phase: Phase of the tested conditions.
        noassist_phase: Phase of the No Assist reference (``phase`` if the same).
        new: The condition the claim is about (H2: the learning assistant).
        reference: The condition it is compared with (H1/H3), ``""`` otherwise.
        noassist: The condition without assistance.
        dv: Column of the dependent variable (lower is better).
        test: Pre-specified test, one of :data:`~analysis.plan.model.TESTS`; the
            other one is the sensitivity analysis.
        sidedness: One of :data:`~analysis.plan.model.SIDEDNESS`.
        alpha: Level of every test of the hypothesis (one-sided when it is).
        correction: One of :data:`~analysis.plan.model.CORRECTIONS`, over the
            decision tests.
        min_complete: Fewest complete participants (every cell of the hypothesis
            with a value) for the hypothesis to be evaluable.
        min_complete_reason: Why this number.
    """

    name: str = field(metadata={"skip": True})
    decision: Decision = field(metadata={"skip": True})
    phase: str = ""
    noassist_phase: str = ""
    new: str = field(default="", metadata=_in("conditions", "new"))
    reference: str = field(default="", metadata=_in("conditions", "reference"))
    noassist: str = field(default="noassist", metadata=_in("conditions", "noassist"))
    dv: str = "effort"
    test: str = "t"
    sidedness: str = "one-sided"
    alpha: float = 0.025
    correction: str = "holm"
    min_complete: int = field(default=6, metadata=_in("min_complete", "n"))
    min_complete_reason: str = field(default="", metadata=_in("min_complete", "reason"))

    def __post_init__(self) -> None:
        """Raise :class:`PlanError` (path below the hypothesis) for an invalid field."""
        one_of("test", self.test, TESTS)
        one_of("sidedness", self.sidedness, SIDEDNESS)
        one_of("correction", self.correction, CORRECTIONS)
        if not (math.isfinite(self.alpha) and 0.0 < self.alpha < 0.5):
            raise PlanError(f"alpha must lie in (0, 0.5), got {self.alpha}", "alpha")
        if not isinstance(self.decision, LikertRule):
            for key in ("phase", "new", "noassist", "dv"):
                if not getattr(self, key):
                    raise PlanError(f"a {self.rule} hypothesis needs a {key}", key)
        if isinstance(self.decision, NoninferiorityRule) and not self.reference:
            raise PlanError("a noninferiority hypothesis needs a reference", "reference")
        if self.min_complete < 3:
            raise PlanError(f"must be at least 3, got {self.min_complete}", "min_complete", "n")

    @property
    def rule(self) -> str:
        """The kind of decision rule, one of :data:`~analysis.plan.decisions.RULES`."""
        return self.decision.kind

    @property
    def magnitude(self) -> Magnitude:
        """The magnitude criterion (none, i.e. 0, for a rule without one)."""
        return getattr(self.decision, "magnitude", Magnitude())

    @property
    def success(self) -> SuccessCriterion | None:
        """The co-primary success criterion (None: none, or a rule without one)."""
        return getattr(self.decision, "success", None)

    def decided_by(self, kind: type[R]) -> R:
        """The decision rule, which must be of ``kind``.

        Raises:
            PlanError: For a hypothesis with another kind of rule.
        """
        if not isinstance(self.decision, kind):
            raise PlanError(f"{self.name} is a {self.rule} hypothesis, not a {kind.kind} one")
        return self.decision

    @property
    def other_test(self) -> str:
        """The sensitivity test (the one not pre-specified)."""
        return "wilcoxon" if self.test == "t" else "t"

    @property
    def alternative(self) -> str:
        """``"less"`` (one-sided, lower is better) or ``"two-sided"``."""
        return "less" if self.sidedness == "one-sided" else "two-sided"

    @property
    def phases(self) -> tuple[str, ...]:
        """The phases the hypothesis reads, in order, without repeats."""
        out = [p for p in (self.noassist_phase, self.phase) if p]
        return tuple(dict.fromkeys(out))


@dataclass(frozen=True)
class AnalysisPlan:
    """A registered analysis plan: one :class:`HypothesisPlan` per hypothesis, in order.

    Attributes:
        hypotheses: The hypotheses, in the order the report lists them.
        source: Where it came from (``"protocol"``, ``"default"``, a file path).
        return_bar: The variants section's round-1 bar.
    """

    hypotheses: tuple[HypothesisPlan, ...]
    source: str = field(default="protocol", compare=False)
    return_bar: ReturnBar = ReturnBar()

    def hypothesis(self, name: str) -> HypothesisPlan:
        """The plan of hypothesis ``name``.

        Raises:
            PlanError: For a name the plan lacks, listing the names.
        """
        for h in self.hypotheses:
            if h.name == name:
                return h
        known = ", ".join(h.name for h in self.hypotheses)
        raise PlanError(f"no hypothesis {name!r} in the plan (hypotheses: {known})")
