"""Each hypothesis' decision rule as per-participant numbers, for the power simulation.

:func:`rule_features` reduces a hypothesis of the plan to a matrix with one
row per complete participant: one column per decision test (the contrast the
test takes; below 0 supports the claim for ``"less"``) and, when the plan
sets a magnitude criterion, the two means it compares. Resampling the rows
resamples participants (:func:`analysis.power.rule_power`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from analysis.hypotheses.decision import margin_contrast
from analysis.hypotheses.learning import rounds_of
from analysis.hypotheses.tables import check_trials, complete_table, means, rows_of
from analysis.plan import HypothesisPlan, LearningRule, LikertRule, NoninferiorityRule
from analysis.stats import likert_differences, participant_slopes


@dataclass(frozen=True)
class RuleFeatures:
    """The per-participant numbers of one hypothesis' decision rule.

    Attributes:
        contrasts: Participants x decision tests, the values each test takes.
        alternative: ``"less"``, ``"greater"`` or ``"two-sided"`` for every test.
        magnitude: Participants x 2 (the condition's and No Assist's means), or None.
        names: The decision tests, in words.
        note: How the rule was reduced (e.g. a model replaced by slopes).
        claimed_below: Whether the claim puts every contrast below 0 (False: above),
            whatever the sidedness: a sample counts only when every mean contrast
            points that way.
    """

    contrasts: np.ndarray
    alternative: str
    magnitude: np.ndarray | None
    names: tuple[str, ...]
    note: str = ""
    claimed_below: bool = True


_NO_SUCCESS = "the success criterion is not simulated (effort tests only)"


def _alternative(h: HypothesisPlan, claim_below: bool) -> str:
    if h.sidedness == "two-sided":
        return "two-sided"
    return "less" if claim_below else "greater"


def rule_features(
    trials: pd.DataFrame, survey: pd.DataFrame | None, h: HypothesisPlan
) -> RuleFeatures:
    """The decision rule of ``h`` on the complete participants of a run.

    Raises:
        NotEvaluable: If fewer than 3 participants are complete or data are missing.
    """
    rule = h.decision
    if isinstance(rule, LikertRule):
        return _likert(survey, h, rule)
    data = check_trials(trials, h.dv)
    if isinstance(rule, NoninferiorityRule):
        return _noninferiority(data, h, rule)
    return _learning(data, h, rule)


def _likert(survey: pd.DataFrame | None, h: HypothesisPlan, rule: LikertRule) -> RuleFeatures:
    """Every scale's per-participant distance above the neutral answer."""
    from analysis.hypotheses.spec import NotEvaluable

    if survey is None or survey.empty:
        raise NotEvaluable("no survey in this run")
    values = pd.to_numeric(survey["value"], errors="coerce")
    scores = survey.assign(value=values).groupby(["participant", "scale"])["value"].mean()
    wide = scores.unstack().dropna()
    if len(wide) < 3:
        raise NotEvaluable(f"{len(wide)} participants answered every scale")
    synthetic = "synthetic" in survey and bool(
        survey["synthetic"].astype("boolean").fillna(False).any()
    )
    return RuleFeatures(
        likert_differences(wide.to_numpy(dtype=float), rule.neutral),
        _alternative(h, claim_below=False),
        None,
        tuple(f"{s} above neutral" for s in wide.columns),
        "synthetic answers: the power of the pipeline, not evidence" if synthetic else "",
        claimed_below=False,
    )


def _noninferiority(
    data: pd.DataFrame, h: HypothesisPlan, rule: NoninferiorityRule
) -> RuleFeatures:
    """The margin contrast(s) to the reference, and both conditions against No Assist."""
    everyone = sorted(map(str, pd.unique(data["participant"])))
    cells = {
        "new": means(data, h.phase, h.new, h.dv),
        "ref": means(data, h.phase, h.reference, h.dv),
        "na": means(data, h.noassist_phase or h.phase, h.noassist, h.dv),
    }
    t = complete_table(cells, everyone, 3, {k: k for k in cells})
    new, ref, na = (t[c].to_numpy() for c in ("new", "ref", "na"))
    columns = [margin_contrast(rule.margin, new, ref, na)]
    names = [f"{h.new} non-inferior to {h.reference}"]
    if rule.also is not None:
        columns.append(margin_contrast(rule.also, new, ref, na))
        names.append(f"{h.new} non-inferior to {h.reference} ({rule.also.kind})")
    least = rule.magnitude.min_reduction
    columns += [new - (1.0 - least) * na, ref - na]
    names += [f"{h.new} < {1 - least:g} {h.noassist}", f"{h.reference} < {h.noassist}"]
    return RuleFeatures(
        np.column_stack(columns), _alternative(h, True), None, tuple(names), _NO_SUCCESS
    )


def _learning(data: pd.DataFrame, h: HypothesisPlan, rule: LearningRule) -> RuleFeatures:
    """Round 1 of every task against No Assist, the slopes, the last round against No Assist."""
    na_phase = h.noassist_phase or h.phase
    everyone = sorted(map(str, pd.unique(data["participant"])))
    rows = rows_of(data, h.phase, h.new, h.dv).dropna(subset=[h.dv])
    rows = rows.assign(round=rounds_of(rows, h))
    last = rule.rounds.count
    rows = rows[rows["round"] <= last]
    cells = {
        f"r{r}": rows[rows["round"] == r].groupby("participant")[h.dv].mean()
        for r in range(1, last + 1)
    }
    cells["na"] = means(data, na_phase, h.noassist, h.dv)
    na_rows = rows_of(data, na_phase, h.noassist, h.dv)
    tasks = sorted(map(str, pd.unique(rows["task"])))
    for task in tasks:
        first = rows[(rows["round"] == 1) & (rows["task"] == task)]
        cells[f"r1:{task}"] = first.groupby("participant")[h.dv].mean()
        cells[f"na:{task}"] = na_rows[na_rows["task"] == task].groupby("participant")[h.dv].mean()
    cells["slope"] = participant_slopes(rows, h.dv, "repetition", "participant")
    t = complete_table(cells, everyone, 3, {k: k for k in cells})
    final, na = (t[c].to_numpy() for c in (f"r{last}", "na"))
    columns = [
        margin_contrast(rule.margin, t[f"r1:{k}"].to_numpy(), t[f"na:{k}"].to_numpy(), na)
        for k in tasks
    ]
    least = rule.magnitude.min_reduction
    columns += [t["slope"].to_numpy(), final - (1.0 - least) * na]
    note = (
        "the random-slope model is replaced by per-participant slopes in the simulation; "
        if rule.trend == "random_slope"
        else ""
    ) + _NO_SUCCESS
    tail = (
        *(f"round 1 of {k} non-inferior to {h.noassist}" for k in tasks),
        "slope < 0",
        f"round {last} < {1 - least:g} {h.noassist}",
    )
    return RuleFeatures(np.column_stack(columns), _alternative(h, True), None, tail, note)
