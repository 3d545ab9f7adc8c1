"""H1 and H3: the new assistant no worse than the reference, and both below No Assist.

Decision tests (on complete participants' means): ``new`` non-inferior to
``reference`` at the plan's margin; ``new`` below No Assist; ``reference``
below No Assist; plus the magnitude criterion when the plan sets one.
"""

from __future__ import annotations

from dataclasses import replace

import pandas as pd

from analysis.hypotheses.decision import (
    below_test,
    decide,
    direction_checks,
    ni_test,
    verdict_words,
)
from analysis.hypotheses.design import Design
from analysis.hypotheses.spec import HypothesisResult, guard
from analysis.hypotheses.success import success_check
from analysis.hypotheses.tables import complete_table, means, of_planned, rows_of
from analysis.hypotheses.wording import checks_text, mean_text, verdicts
from analysis.plan import HypothesisPlan, NoninferiorityRule, decision_rule


def noninferior(
    trials: pd.DataFrame, h: HypothesisPlan, note: str, design: Design | None = None
) -> HypothesisResult:
    """One non-inferiority hypothesis (H1, H3) of the plan on one run."""
    claim = decision_rule(h)
    na_phase = h.noassist_phase or h.phase
    planned = None if design is None else design.participants

    def run() -> HypothesisResult:
        rule = h.decided_by(NoninferiorityRule)
        k_phase = None if design is None else design.planned(h.phase)
        k_na = None if design is None else design.planned(na_phase)
        cells = {
            "new": means(trials, h.phase, h.new, h.dv, k_phase),
            "ref": means(trials, h.phase, h.reference, h.dv, k_phase),
            "na": means(trials, na_phase, h.noassist, h.dv, k_na),
        }
        where = {
            "new": f"{h.new} in {h.phase}",
            "ref": f"{h.reference} in {h.phase}",
            "na": f"{h.noassist} in {na_phase}",
        }
        everyone = sorted(map(str, pd.unique(trials["participant"])))
        table = complete_table(cells, everyone, h.min_complete, where, planned)
        new, ref, na = (table[c].to_numpy() for c in ("new", "ref", "na"))
        kept = trials[trials["participant"].isin(table.index)]
        tests = [
            ni_test(
                h, rule.margin, new, ref, na, (h.new, h.reference, h.noassist), (h.phase, h.phase)
            ),
        ]
        if rule.also is not None:  # the second margin, e.g. a ratio to the reference
            names = (h.new, h.reference, h.noassist)
            also = f" ({rule.also.kind} {rule.also.value:g})"
            second = ni_test(h, rule.also, new, ref, na, names, (h.phase, h.phase), also)
            tests.append(replace(second, conditions=None))  # one mark per pair on the figures
        tests += [
            below_test(
                h, new, na, (h.new, h.noassist), (h.phase, na_phase), rule.magnitude.min_reduction
            ),
            below_test(h, ref, na, (h.reference, h.noassist), (h.phase, na_phase)),
        ]
        checks = []
        if rule.success is not None:
            rows_new = rows_of(kept, h.phase, h.new, h.dv)
            rows_ref = rows_of(kept, h.phase, h.reference, h.dv)
            checks.append(success_check(h, rows_new, rows_ref, (h.new, h.reference)))
        checks += direction_checks(tests)
        tests, holds, other = decide(h, tests, checks)
        verdict, sensitivity = verdict_words(h, holds, other)
        magnitude = checks_text(checks)
        summary = (
            f"{h.name} {verdict} (n = {of_planned(len(table), everyone, planned)}). "
            f"Mean {h.dv}: {mean_text(h.new, new)}, {mean_text(h.reference, ref)}, "
            f"{mean_text(h.noassist, na)}. {verdicts(tests)}.{magnitude} {sensitivity}{note}"
        )
        return HypothesisResult(h.name, claim, verdict, tests, summary, checks=checks)

    return guard(h.name, claim, run)
