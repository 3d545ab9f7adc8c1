"""The decision rule of a hypothesis in words, generated from its plan."""

from __future__ import annotations

from analysis.plan.model import HypothesisPlan

_TESTS = {"t": "one-sample t-test", "wilcoxon": "Wilcoxon signed-rank test"}


def _level(h: HypothesisPlan) -> str:
    correction = ", Holm over these tests" if h.correction == "holm" else ", no correction"
    return f"{h.sidedness} α = {h.alpha:g}{correction}; all must pass"


def _magnitude(h: HypothesisPlan, what: str) -> str:
    if h.min_reduction <= 0:
        return ""
    return f", and {what}'s mean is at least {h.min_reduction:.0%} below No Assist's"


def decision_rule(h: HypothesisPlan) -> str:
    """The claim and its decision rule, as the report prints it."""
    test = _TESTS[h.test]
    other = _TESTS[h.other_test]
    done = (
        f"Pre-specified test: {test} ({_level(h)}); the {other} is a sensitivity "
        f"analysis. Evaluable with at least {h.min_complete} complete participants."
    )
    if h.rule == "noninferiority":
        assert h.margin is not None
        na = h.noassist_phase or h.phase
        return (
            f"On {h.phase}, {h.new} needs no more {h.dv} than {h.reference} "
            f"(non-inferiority: {h.new} {h.margin.describe()}) and both need less than "
            f"{h.noassist} ({na}){_magnitude(h, h.new)}. {done}"
        )
    if h.rule == "learning":
        assert h.margin is not None
        trend = (
            "the mean of per-participant least-squares slopes over repetitions is below 0"
            if h.trend == "slopes"
            else "the fixed slope of a random-slope mixed model (converged) is below 0"
        )
        margin = h.margin.describe().replace("the reference", h.noassist)
        return (
            f"On {h.phase}, {h.new} does no harm on the first encounter (round 1 "
            f"non-inferior to {h.noassist}: {margin}), "
            f"improves ({trend}) and its round {h.n_rounds} needs less {h.dv} than "
            f"{h.noassist}{_magnitude(h, f'round {h.n_rounds}')} (rounds of {h.round_size} "
            f"repetitions per task). {done}"
        )
    return (
        f"Every survey scale (participant mean of its items) lies above the neutral "
        f"{h.neutral:g}. {done} Synthetic answers are not evidence."
    )
