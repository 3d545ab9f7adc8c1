"""H1 and H3: the new assistant no worse than the reference, and both below No Assist.

Decision tests (on complete participants' means): ``new`` non-inferior to
``reference`` at the plan's margin; ``new`` below No Assist; ``reference``
below No Assist; plus the magnitude criterion when the plan sets one.
"""

from __future__ import annotations

import pandas as pd

from analysis.hypotheses.decision import (
    below_test,
    decide,
    magnitude_check,
    ni_test,
    verdict_words,
)
from analysis.hypotheses.spec import HypothesisResult, guard
from analysis.hypotheses.tables import complete_table, means
from analysis.hypotheses.wording import mean_text, verdicts
from analysis.plan import HypothesisPlan, decision_rule


def noninferior(trials: pd.DataFrame, h: HypothesisPlan, note: str) -> HypothesisResult:
    """One non-inferiority hypothesis (H1, H3) of the plan on one run."""
    claim = decision_rule(h)
    na_phase = h.noassist_phase or h.phase

    def run() -> HypothesisResult:
        assert h.margin is not None
        cells = {
            "new": means(trials, h.phase, h.new, h.dv),
            "ref": means(trials, h.phase, h.reference, h.dv),
            "na": means(trials, na_phase, h.noassist, h.dv),
        }
        where = {
            "new": f"{h.new} in {h.phase}",
            "ref": f"{h.reference} in {h.phase}",
            "na": f"{h.noassist} in {na_phase}",
        }
        everyone = sorted(map(str, pd.unique(trials["participant"])))
        table = complete_table(cells, everyone, h.min_complete, where)
        new, ref, na = (table[c].to_numpy() for c in ("new", "ref", "na"))
        tests = [
            ni_test(
                h, h.margin, new, ref, na, (h.new, h.reference, h.noassist), (h.phase, h.phase)
            ),
            below_test(h, new, na, (h.new, h.noassist), (h.phase, na_phase)),
            below_test(h, ref, na, (h.reference, h.noassist), (h.phase, na_phase)),
        ]
        checks = [magnitude_check(h, new, na, h.new)] if h.min_reduction > 0 else []
        tests, holds, other = decide(h, tests, checks)
        verdict, sensitivity = verdict_words(h, holds, other)
        magnitude = "".join(
            f" {c['criterion']}: {c['value']:.0%} (needs {c['required']:.0%})." for c in checks
        )
        summary = (
            f"{h.name} {verdict} (n = {len(table)} complete of {len(everyone)} participants). "
            f"Mean {h.dv}: {mean_text(h.new, new)}, {mean_text(h.reference, ref)}, "
            f"{mean_text(h.noassist, na)}. {verdicts(tests)}.{magnitude} {sensitivity}{note}"
        )
        return HypothesisResult(h.name, claim, verdict, tests, summary, checks=checks)

    return guard(h.name, claim, run)
