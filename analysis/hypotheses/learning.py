"""H2: no harm on the first encounter, improvement over the rounds, and meaningful help at the end.

Decision tests (complete participants: every round and No Assist): round 1 of
the assistant non-inferior to No Assist at the plan's margin; the improvement
(per-participant least-squares slopes over repetitions below 0, or the fixed
slope of a converged random-slope mixed model); the last round below No
Assist, with the magnitude criterion. A model that does not converge (or
fails numerically) makes H2 "not evaluable". The other trend method and the
rm-ANOVA over rounds (Greenhouse-Geisser always applied) are reported as
sensitivity analyses.
"""

from __future__ import annotations

from dataclasses import replace

import pandas as pd

from analysis.hypotheses.decision import below_test, decide, magnitude_check, ni_test, verdict_words
from analysis.hypotheses.spec import HypothesisResult, NotEvaluable, guard
from analysis.hypotheses.tables import complete_table, means, rows_of
from analysis.hypotheses.wording import mean_text, verdicts
from analysis.plan import HypothesisPlan, decision_rule
from analysis.stats import (
    Alternative,
    ConvergenceError,
    StatsError,
    TestResult,
    contrast_test,
    mixed_model_trend,
    participant_slopes,
    rm_anova,
)


def _trend(h: HypothesisPlan, rows: pd.DataFrame, method: str) -> TestResult:
    alternative: Alternative = "less" if h.sidedness == "one-sided" else "two-sided"
    comparison = f"{h.dv} of {h.new} over repetitions ({h.phase})"
    if method == "slopes":
        slopes = participant_slopes(rows, h.dv, "repetition", "participant")
        test = contrast_test(
            slopes.to_numpy(),
            comparison=f"{comparison}: per-participant slopes",
            contrast="slope",
            claim=f"the {h.dv} of {h.new} falls over repetitions",
            test=h.test,
            alpha=h.alpha,
            alternative=alternative,
        )
    else:
        test = mixed_model_trend(
            rows,
            h.dv,
            "repetition",
            "participant",
            comparison=f"{comparison}: random-slope mixed model",
            alpha=h.alpha,
            alternative=alternative,
            random_slope=True,
            require_converged=True,
        )
    return replace(test, phase=h.phase)


def learning(trials: pd.DataFrame, h: HypothesisPlan, note: str) -> HypothesisResult:
    """H2 of the plan on one run."""
    claim = decision_rule(h)
    last = h.n_rounds
    na_phase = h.noassist_phase or h.phase

    def run() -> HypothesisResult:
        assert h.margin is not None
        rows = rows_of(trials, h.phase, h.new, h.dv).dropna(subset=[h.dv])
        rows = rows.assign(round=rows["repetition"].astype(int) // h.round_size + 1)
        rows = rows[rows["round"] <= h.n_rounds]
        cells = {
            f"r{r}": rows[rows["round"] == r].groupby("participant")[h.dv].mean()
            for r in range(1, last + 1)
        }
        cells["na"] = means(trials, na_phase, h.noassist, h.dv)
        where = {f"r{r}": f"{h.new} round {r} in {h.phase}" for r in range(1, last + 1)}
        where["na"] = f"{h.noassist} in {na_phase}"
        everyone = sorted(map(str, pd.unique(trials["participant"])))
        table = complete_table(cells, everyone, h.min_complete, where)
        rows = rows[rows["participant"].astype(str).isin(table.index)]
        first, final, na = (table[c].to_numpy() for c in ("r1", f"r{last}", "na"))
        try:
            trend = _trend(h, rows, h.trend)
        except ConvergenceError as err:
            raise NotEvaluable(f"the {h.trend} trend model did not converge ({err})") from err
        label = f"{h.new} round {last}"
        tests = [
            ni_test(
                h,
                h.margin,
                first,
                na,
                na,
                (f"{h.new} round 1", h.noassist, h.noassist),
                (h.phase, na_phase),
            ),
            trend,
            below_test(h, final, na, (label, h.noassist), (h.phase, na_phase)),
        ]
        checks = [magnitude_check(h, final, na, label)] if h.min_reduction > 0 else []
        tests, holds, other = decide(h, tests, checks)
        verdict, sensitivity_text = verdict_words(h, holds, other)
        sensitivity, notes = [], []
        other_trend = "random_slope" if h.trend == "slopes" else "slopes"
        try:
            sensitivity.append(_trend(h, rows, other_trend))
        except StatsError as err:
            notes.append(f"the {other_trend} trend was not estimable ({err})")
        long = table.drop(columns="na").reset_index(names="participant")
        long = long.melt(id_vars="participant", var_name="round", value_name=h.dv)
        try:
            omnibus = rm_anova(
                long,
                h.dv,
                "round",
                "participant",
                comparison=f"{h.dv} of {h.new} over rounds 1-{last} ({h.phase})",
                alpha=h.alpha,
                correction="always",
            )
            sensitivity.append(replace(omnibus, phase=h.phase))
        except StatsError as err:
            notes.append(f"the rm-ANOVA over rounds was not estimable ({err})")
        round_means = ", ".join(mean_text(f"round {r}", table[f"r{r}"]) for r in range(1, last + 1))
        magnitude = "".join(
            f" {c['criterion']}: {c['value']:.0%} (needs {c['required']:.0%})." for c in checks
        )
        extra = f" Sensitivity: {'; '.join(notes)}." if notes else ""
        summary = (
            f"{h.name} {verdict} (n = {len(table)} complete of {len(everyone)} participants). Mean "
            f"{h.dv} of {h.new} by round: {round_means}; {mean_text(h.noassist, na)}. "
            f"{verdicts(tests)}.{magnitude} {sensitivity_text}{extra}{note}"
        )
        return HypothesisResult(h.name, claim, verdict, tests, summary, sensitivity, checks=checks)

    return guard(h.name, claim, run)
