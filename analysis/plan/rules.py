"""The decision rule of a hypothesis in words, generated from its plan."""

from __future__ import annotations

from analysis.plan.decisions import LearningRule, LikertRule, NoninferiorityRule
from analysis.plan.hypothesis import HypothesisPlan

_TESTS = {"t": "one-sample t-test", "wilcoxon": "Wilcoxon signed-rank test"}


def _level(h: HypothesisPlan) -> str:
    correction = ", Holm over these tests" if h.correction == "holm" else ", no correction"
    return f"{h.sidedness} α = {h.alpha:g}{correction}; all must pass"


def _magnitude(h: HypothesisPlan, what: str) -> str:
    least = h.magnitude.min_reduction
    if least <= 0:
        return ""
    return (
        f", and {what} needs at least {least:.0%} less than No Assist (tested: "
        f"{what} - {1 - least:g} {h.noassist} < 0)"
    )


def _counting(h: HypothesisPlan, versus: str) -> str:
    """How failed trials count, completeness and direction, in words."""
    criterion = getattr(h.decision, "success", None)
    success = (
        f" Success is co-primary: {h.new}'s success rate may lie at most "
        f"{criterion.margin:.0%} below {versus}'s (lower {1 - 2 * h.alpha:.0%} bound of the "
        "difference, Newcombe's score interval over the kept trials)."
        if criterion is not None
        else " No success criterion is registered: failed trials count only by their effort."
    )
    return (
        " Failed trials (timeout or abort) count with the effort recorded up to their end, "
        "i.e. censored at the timeout, never dropped." + success + " A participant is complete "
        "with every planned trial of every cell kept; each test's estimate must point the "
        "claimed way, whatever the sidedness."
    )


def noassist_order(h: HypothesisPlan) -> str:
    """Where No Assist is measured against the tested conditions, in words."""
    na = h.noassist_phase or h.phase
    if na == h.phase:
        return (
            f" No Assist is measured in {h.phase} itself, in the participant's condition "
            "order of that phase (counterbalanced when the phase is)."
        )
    return (
        f" No Assist is measured in {na}, a phase of its own, not counterbalanced with "
        f"{h.phase}: whichever runs later gains from practice (to counterbalance it, list "
        f"{h.noassist} among {h.phase}'s conditions and set noassist_phase: {h.phase})."
    )


def decision_rule(h: HypothesisPlan) -> str:
    """The claim and its decision rule, as the report prints it."""
    test = _TESTS[h.test]
    other = _TESTS[h.other_test]
    done = (
        f"Pre-specified test: {test} ({_level(h)}); the {other} is a sensitivity "
        f"analysis. Evaluable with at least {h.min_complete} complete participants."
    )
    rule = h.decision
    if isinstance(rule, NoninferiorityRule):
        na = h.noassist_phase or h.phase
        return (
            f"On {h.phase}, {h.new} needs no more {h.dv} than {h.reference} "
            f"(non-inferiority: {h.new} {rule.margin.describe()}"
            f"{'' if rule.also is None else ', and ' + rule.also.describe()}) "
            "and both need less than "
            f"{h.noassist} ({na}){_magnitude(h, h.new)}. {done}"
            f"{_counting(h, h.reference)}{noassist_order(h)}"
        )
    if isinstance(rule, LearningRule):
        trend = (
            "the mean of per-participant least-squares slopes over repetitions is below 0"
            if rule.trend == "slopes"
            else "the fixed slope of a random-slope mixed model (converged) is below 0"
        )
        margin = rule.margin.describe().replace("the reference", h.noassist)
        last = rule.rounds.count
        return (
            f"On {h.phase}, {h.new} does no harm on the first encounter (round 1 of every "
            f"task on its own non-inferior to {h.noassist}: {margin}), "
            f"improves ({trend}) and its round {last} needs less {h.dv} than "
            f"{h.noassist}{_magnitude(h, f'round {last}')} (rounds of {rule.rounds.size} "
            f"repetitions per task, from the recorded model round). {done}"
            f"{_counting(h, h.noassist)}"
        )
    likert = h.decided_by(LikertRule)
    return (
        f"Every survey scale (participant mean of its items) lies above the neutral "
        f"{likert.neutral:g}, the estimate above it. {done} Synthetic answers are not evidence."
    )
