"""The analysis plan's model: what is tested, how, and what decides (DESIGN §7).

A plan is registered with the protocol (its ``analysis:`` section) before any
data exist. Per hypothesis it names the decision rule's kind, the phase(s) and
conditions, the dependent variable, the pre-specified test (the other test is
reported as a sensitivity analysis), the sidedness and α, the non-inferiority
margin with the reason for it, the magnitude the paper's "meaningful help"
needs, the minimum number of complete participants, and the multiplicity
correction. The words of the decision rule are generated from these fields
(:mod:`analysis.plan.rules`), so the text cannot disagree with what is computed.

This module uses the standard library only: :mod:`study.protocol` validates a
protocol's ``analysis:`` section into these types without loading pandas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from analysis.errors import AnalysisError

RULES: tuple[str, ...] = ("noninferiority", "learning", "likert")
"""Kinds of decision rule: H1/H3 (no worse than a reference and below No Assist), H2, Likert."""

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
class HypothesisPlan:
    """The registered analysis of one hypothesis.

    Attributes:
        name: ``"H1"``, ``"H2"``, ``"H3"``, ``"Likert"``...
        rule: Kind of decision rule, one of :data:`RULES`.
        phase: Phase of the tested conditions.
        noassist_phase: Phase of the No Assist reference (``phase`` if the same).
        new: The condition the claim is about (H2: the learning assistant).
        reference: The condition it is compared with (H1/H3), ``""`` otherwise.
        noassist: The condition without assistance.
        dv: Column of the dependent variable (lower is better).
        test: Pre-specified test, one of :data:`TESTS`; the other one is the
            sensitivity analysis.
        sidedness: One of :data:`SIDEDNESS`.
        alpha: Level of every test of the hypothesis (one-sided when it is).
        correction: One of :data:`CORRECTIONS`, over the decision tests.
        margin: Non-inferiority margin (H1/H3: new vs reference; H2: round 1 vs
            No Assist); None for Likert.
        sensitivity: Other margin values reported alongside (same kind).
        min_reduction: Magnitude criterion: the estimated share by which the
            assisted condition's mean lies below No Assist must reach this
            (0: significance alone decides).
        min_reduction_reason: Why this magnitude.
        min_complete: Fewest complete participants (every cell of the hypothesis
            with a value) for the hypothesis to be evaluable.
        min_complete_reason: Why this number.
        trend: H2's improvement test, one of :data:`TRENDS`.
        round_size: H2: repetitions per task in one retraining round.
        n_rounds: H2: retraining rounds.
        neutral: Likert: the neutral point of the scale.
        success_margin: Co-primary success criterion: the assisted condition's success
            rate may lie at most this far below its comparator's (the reference; H2:
            No Assist), by the lower bound of the difference; None: no criterion.
        success_reason: Why this success margin.
        also_margin: A second non-inferiority margin the new condition must pass too
            (H1/H3), e.g. a ratio to the reference beside a share of its benefit, so a
            reference that helps a lot cannot be trailed by a large factor; None: none.
    """

    name: str
    rule: str
    phase: str = ""
    noassist_phase: str = ""
    new: str = ""
    reference: str = ""
    noassist: str = "noassist"
    dv: str = "effort"
    test: str = "t"
    sidedness: str = "one-sided"
    alpha: float = 0.025
    correction: str = "holm"
    margin: Margin | None = None
    sensitivity: tuple[float, ...] = ()
    min_reduction: float = 0.0
    min_reduction_reason: str = ""
    min_complete: int = 6
    min_complete_reason: str = ""
    trend: str = "slopes"
    round_size: int = 3
    n_rounds: int = 3
    neutral: float = 4.0
    success_margin: float | None = None
    success_reason: str = ""
    also_margin: Margin | None = None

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

    def check(self) -> None:
        """Raise :class:`PlanError` (path below the hypothesis) for an invalid field."""
        for key, value, known in (
            ("rule", self.rule, RULES),
            ("test", self.test, TESTS),
            ("sidedness", self.sidedness, SIDEDNESS),
            ("correction", self.correction, CORRECTIONS),
            ("trend", self.trend, TRENDS),
        ):
            if value not in known:
                raise PlanError(f"unknown {key} {value!r} (known: {', '.join(known)})", key)
        if not (math.isfinite(self.alpha) and 0.0 < self.alpha < 0.5):
            raise PlanError(f"alpha must lie in (0, 0.5), got {self.alpha}", "alpha")
        if self.rule != "likert":
            for key in ("phase", "new", "noassist", "dv"):
                if not getattr(self, key):
                    raise PlanError(f"a {self.rule} hypothesis needs a {key}", key)
            if self.margin is None:
                raise PlanError(f"a {self.rule} hypothesis needs a margin", "margin")
        if self.rule == "noninferiority" and not self.reference:
            raise PlanError("a noninferiority hypothesis needs a reference", "reference")
        if self.rule == "learning" and self.margin is not None and self.margin.kind == "share":
            raise PlanError(
                "a learning hypothesis compares round 1 with No Assist itself: use a ratio "
                "or absolute margin, a share of No Assist's benefit over itself is 0",
                "margin",
                "kind",
            )
        if self.margin is not None:
            check_margin(self.margin, ("margin",))
            for i, other in enumerate(self.sensitivity):
                check_margin(self.margin.with_value(other), ("sensitivity", i))
        if not (math.isfinite(self.min_reduction) and 0.0 <= self.min_reduction < 1.0):
            raise PlanError(
                f"must lie in [0, 1), got {self.min_reduction}", "magnitude", "min_reduction"
            )
        if self.min_complete < 3:
            raise PlanError(f"must be at least 3, got {self.min_complete}", "min_complete", "n")
        if self.also_margin is not None:
            if self.rule != "noninferiority":
                raise PlanError("only a noninferiority hypothesis takes a second margin", "also")
            check_margin(self.also_margin, ("also",))
        if self.success_margin is not None and not (
            math.isfinite(self.success_margin) and 0.0 < self.success_margin < 1.0
        ):
            raise PlanError(f"must lie in (0, 1), got {self.success_margin}", "success", "margin")
        if self.round_size < 1 or self.n_rounds < 2:
            raise PlanError(
                f"need round_size >= 1 and n_rounds >= 2, got {self.round_size} and "
                f"{self.n_rounds}",
                "rounds",
            )


def check_margin(margin: Margin, path: tuple[str | int, ...]) -> None:
    """Raise :class:`PlanError` at ``path`` for a margin outside its kind's range."""
    if margin.kind not in MARGIN_KINDS:
        raise PlanError(
            f"unknown kind {margin.kind!r} (known: {', '.join(MARGIN_KINDS)})", *path, "kind"
        )
    v = margin.value
    ok = math.isfinite(v) and (
        (margin.kind == "share" and 0.0 < v < 1.0)
        or (margin.kind == "ratio" and v > 1.0)
        or (margin.kind == "absolute" and v > 0.0)
    )
    if not ok:
        expected = {"share": "in (0, 1)", "ratio": "above 1", "absolute": "above 0"}[margin.kind]
        raise PlanError(f"a {margin.kind} margin must lie {expected}, got {v}", *path, "value")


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
        """Raise :class:`PlanError` (path below ``return_bar``) for a value out of range."""
        if not (math.isfinite(self.ratio) and self.ratio > 0.0):
            raise PlanError(f"must be above 0, got {self.ratio}", "return_bar", "ratio")
        if not (math.isfinite(self.success) and 0.0 <= self.success <= 1.0):
            raise PlanError(f"must lie in [0, 1], got {self.success}", "return_bar", "success")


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
