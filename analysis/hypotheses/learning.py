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

from analysis.hypotheses.decision import (
    below_test,
    decide,
    direction_checks,
    ni_test,
    verdict_words,
)
from analysis.hypotheses.design import Design
from analysis.hypotheses.spec import HypothesisResult, NotEvaluable, guard
from analysis.hypotheses.success import success_check
from analysis.hypotheses.tables import (
    complete_table,
    of_planned,
    planned_means,
    rows_of,
)
from analysis.hypotheses.wording import checks_text, mean_text, verdicts
from analysis.plan import HypothesisPlan, LearningRule, decision_rule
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


def rounds_of(rows: pd.DataFrame, h: HypothesisPlan) -> pd.Series:
    """Each trial's retraining round (1, 2...) within its participant and task.

    From the recorded ``model_round`` when every row has one (>= 0): its rank among the
    participant's model rounds of that task, so a round is what the model was, not a
    count of repetitions; else ``repetition // round_size + 1``.

    Raises:
        NotEvaluable: If the recorded rounds do not hold ``round_size`` repetitions each
            (the plan's rounds and the protocol's retraining cadence disagree).
    """
    rounds = h.decided_by(LearningRule).rounds
    size, count = rounds.size, rounds.count
    by_count = rows["repetition"].astype(int) // size + 1
    if "model_round" not in rows:
        return by_count
    recorded = pd.to_numeric(rows["model_round"], errors="coerce")
    if not (recorded >= 0).all():
        return by_count
    keys = [rows["participant"].astype(str), rows["task"].astype(str)]
    rank = recorded.groupby(keys).rank(method="dense").astype(int)
    sizes = rows.groupby([*keys, rank.rename("round")])["repetition"].count()
    full = sizes[sizes.index.get_level_values(-1) <= count]
    if (full != size).any():
        bad = full[full != size]
        who = ", ".join(f"{key}: {n}" for key, n in bad.head(4).items())
        raise NotEvaluable(
            f"the recorded model rounds do not hold {size} repetitions each as the "
            f"plan's rounds say ({who}): the plan's rounds.size and the protocol's "
            "retrain_every disagree"
        )
    return rank


def learning(
    trials: pd.DataFrame, h: HypothesisPlan, note: str, design: Design | None = None
) -> HypothesisResult:
    """H2 of the plan on one run."""
    claim = decision_rule(h)
    rule = h.decided_by(LearningRule)
    last = rule.rounds.count
    na_phase = h.noassist_phase or h.phase
    planned = None if design is None else design.participants

    def run() -> HypothesisResult:
        rows = rows_of(trials, h.phase, h.new, h.dv).dropna(subset=[h.dv])
        rows = rows.assign(round=rounds_of(rows, h))
        rows = rows[rows["round"] <= rule.rounds.count]
        na_rows = rows_of(trials, na_phase, h.noassist, h.dv).dropna(subset=[h.dv])
        known = None if design is None else design.tasks.get(h.phase)
        tasks = sorted(known) if known else sorted(map(str, pd.unique(rows["task"])))
        per_round = None if known is None else rule.rounds.size * len(tasks)
        k_task = None if design is None else design.planned(na_phase, tasks[0])
        cells = {
            f"r{r}": planned_means(rows[rows["round"] == r], h.dv, per_round)
            for r in range(1, last + 1)
        }
        k_na = None if design is None else design.planned(na_phase)
        cells["na"] = planned_means(na_rows, h.dv, k_na)
        where = {f"r{r}": f"{h.new} round {r} in {h.phase}" for r in range(1, last + 1)}
        where["na"] = f"{h.noassist} in {na_phase}"
        for task in tasks:  # round 1 and No Assist of every task, for the per-task harm
            first_rows = rows[(rows["round"] == 1) & (rows["task"] == task)]
            cells[f"r1:{task}"] = planned_means(
                first_rows, h.dv, None if design is None else rule.rounds.size
            )
            cells[f"na:{task}"] = planned_means(na_rows[na_rows["task"] == task], h.dv, k_task)
            where[f"r1:{task}"] = f"{h.new} round 1 of {task}"
            where[f"na:{task}"] = f"{h.noassist} of {task}"
        everyone = sorted(map(str, pd.unique(trials["participant"])))
        table = complete_table(cells, everyone, h.min_complete, where, planned)
        rows = rows[rows["participant"].astype(str).isin(table.index)]
        final, na = (table[c].to_numpy() for c in (f"r{last}", "na"))
        try:
            trend = _trend(h, rows, rule.trend)
        except ConvergenceError as err:
            raise NotEvaluable(f"the {rule.trend} trend model did not converge ({err})") from err
        label = f"{h.new} round {last}"
        harm = []
        for task in tasks:  # an intersection: round 1 of each new task must pass on its own
            first, na_task = table[f"r1:{task}"].to_numpy(), table[f"na:{task}"].to_numpy()
            harm.append(
                ni_test(
                    h,
                    rule.margin,
                    first,
                    na_task,
                    na_task,
                    (f"{h.new} round 1 of {task}", h.noassist, h.noassist),
                    (h.phase, na_phase),
                )
            )
        tests = [
            *harm,
            trend,
            below_test(
                h, final, na, (label, h.noassist), (h.phase, na_phase), rule.magnitude.min_reduction
            ),
        ]
        checks = []
        if rule.success is not None:
            kept = trials[trials["participant"].isin(table.index)]
            first_rows = rows[rows["round"] == 1]
            na_kept = rows_of(kept, na_phase, h.noassist, h.dv)
            checks.append(success_check(h, first_rows, na_kept, (f"{h.new} round 1", h.noassist)))
        checks += direction_checks(tests)
        tests, holds, other = decide(h, tests, checks)
        verdict, sensitivity_text = verdict_words(h, holds, other)
        sensitivity, notes = [], []
        other_trend = "random_slope" if rule.trend == "slopes" else "slopes"
        try:
            sensitivity.append(_trend(h, rows, other_trend))
        except StatsError as err:
            notes.append(f"the {other_trend} trend was not estimable ({err})")
        long = table[[f"r{r}" for r in range(1, last + 1)]].reset_index(names="participant")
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
        magnitude = checks_text(checks)
        extra = f" Sensitivity: {'; '.join(notes)}." if notes else ""
        summary = (
            f"{h.name} {verdict} (n = {of_planned(len(table), everyone, planned)}). Mean "
            f"{h.dv} of {h.new} by round: {round_means}; {mean_text(h.noassist, na)}. "
            f"{verdicts(tests)}.{magnitude} {sensitivity_text}{extra}{note}"
        )
        return HypothesisResult(h.name, claim, verdict, tests, summary, sensitivity, checks=checks)

    return guard(h.name, claim, run)
