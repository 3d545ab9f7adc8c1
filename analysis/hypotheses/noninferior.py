"""H1 and H3: the new assistant no worse than the reference, and both below No Assist."""

from __future__ import annotations

from dataclasses import replace

import pandas as pd

from analysis.hypotheses.spec import HypothesisResult, HypothesisSpec, guard, significant
from analysis.hypotheses.tables import means, pair
from analysis.hypotheses.wording import decision, mean_text, verdicts
from analysis.stats import TestResult, holm, non_inferiority, paired_comparison


def noninferior_family(
    trials: pd.DataFrame,
    spec: HypothesisSpec,
    *,
    new: tuple[str, str],
    reference: tuple[str, str],
    noassist_phase: str,
) -> tuple[list[TestResult], pd.Series, pd.Series, pd.Series]:
    """NI of ``new`` vs ``reference`` and both below No Assist; (phase, condition) pairs."""
    dv = spec.dv
    s_new = means(trials, *new, dv)
    s_ref = means(trials, *reference, dv)
    s_na = means(trials, noassist_phase, spec.noassist, dv)
    phase = new[0]
    ni = non_inferiority(
        *pair(s_new, s_ref),
        margin=spec.margin,
        comparison=f"{dv}: {new[1]} vs {reference[1]} ({phase}), margin {spec.margin:g}",
        labels=(new[1], reference[1]),
        alpha=spec.alpha,
        measure=dv,
    )
    ni = replace(ni, phase=phase, conditions=(new[1], reference[1]), reference_phase=reference[0])
    vs_na = [
        replace(
            paired_comparison(
                *pair(series, s_na),
                comparison=f"{dv}: {cond} ({phase}) vs {spec.noassist} ({noassist_phase})",
                labels=(cond, spec.noassist),
                alpha=spec.alpha,
                alternative="less",
                measure=dv,
            ),
            phase=phase,
            conditions=(cond, spec.noassist),
            reference_phase=noassist_phase,
        )
        for cond, series in ((new[1], s_new), (reference[1], s_ref))
    ]
    return holm([ni, *vs_na]), s_new, s_ref, s_na


def h1(trials: pd.DataFrame, spec: HypothesisSpec, note: str) -> HypothesisResult:
    """H1 on one run: the assistant no worse than Bayes on the known tasks."""
    claim = (
        f"On the known goals ({spec.known_phase}), {spec.sari} needs no more {spec.dv} than "
        f"{spec.bayes} (non-inferiority, margin {spec.margin:g}) and both need less than "
        f"{spec.noassist} ({spec.demos_phase}); supported iff all three one-sided tests are "
        f"significant at {spec.alpha:g} after Holm correction."
    )
    return noninferior_hypothesis(
        "H1",
        claim,
        trials,
        spec,
        note,
        new=(spec.known_phase, spec.sari),
        reference=(spec.known_phase, spec.bayes),
        noassist_phase=spec.demos_phase,
    )


def h3(trials: pd.DataFrame, spec: HypothesisSpec, note: str) -> HypothesisResult:
    """H3 on one run: the assistant trained on all data no worse than the task's own."""
    claim = (
        f"On the revisited tasks ({spec.revisit_phase}), {spec.sari_all} needs no more "
        f"{spec.dv} than {spec.sari_task} (non-inferiority, margin {spec.margin:g}) and both "
        f"need less than {spec.noassist}; supported iff all three one-sided tests are "
        f"significant at {spec.alpha:g} after Holm correction."
    )
    return noninferior_hypothesis(
        "H3",
        claim,
        trials,
        spec,
        note,
        new=(spec.revisit_phase, spec.sari_all),
        reference=(spec.revisit_phase, spec.sari_task),
        noassist_phase=spec.revisit_phase,
    )


def noninferior_hypothesis(
    name: str,
    claim: str,
    trials: pd.DataFrame,
    spec: HypothesisSpec,
    note: str,
    *,
    new: tuple[str, str],
    reference: tuple[str, str],
    noassist_phase: str,
) -> HypothesisResult:
    """H1 and H3: ``new`` no worse than ``reference``, and both below No Assist."""

    def run() -> HypothesisResult:
        tests, s_new, s_ref, s_na = noninferior_family(
            trials, spec, new=new, reference=reference, noassist_phase=noassist_phase
        )
        supported = all(significant(t, spec.alpha) for t in tests)
        summary = (
            f"{name} {decision(supported)} (n = {tests[0].n} participants). Mean {spec.dv}: "
            f"{mean_text(new[1], s_new)}, {mean_text(reference[1], s_ref)}, "
            f"{mean_text(spec.noassist, s_na)}. {verdicts(tests)}.{note}"
        )
        return HypothesisResult(name, claim, supported, tests, summary)

    return guard(name, claim, run)
