"""The entry point: :func:`evaluate` tests every hypothesis of the analysis plan on one run."""

from __future__ import annotations

import pandas as pd

from analysis.hypotheses.design import Design
from analysis.hypotheses.learning import learning
from analysis.hypotheses.likert import likert
from analysis.hypotheses.noninferior import noninferior
from analysis.hypotheses.spec import HypothesisResult
from analysis.hypotheses.tables import check_trials
from analysis.hypotheses.wording import dropped_note
from analysis.plan import AnalysisPlan, default_plan


def evaluate(
    trials: pd.DataFrame,
    survey: pd.DataFrame | None = None,
    *,
    plan: AnalysisPlan | None = None,
    design: Design | None = None,
) -> list[HypothesisResult]:
    """Evaluate every hypothesis of ``plan`` on one run.

    Args:
        trials: One row per trial with at least ``participant, phase, condition,
            repetition`` and each hypothesis' dependent variable.
        survey: One row per answer (``participant, scale, item, value``, optionally
            ``synthetic``), or None.
        plan: The registered analysis plan; :func:`analysis.plan.default_plan` if None.
        design: The planned participants and trials (:class:`Design`); None counts
            completeness against the recorded participants and any number of trials
            (the summary then says "of N participants", not "of N planned").

    Returns:
        One result per hypothesis of the plan, in its order; a hypothesis the data
        cannot decide is "not evaluable" and its summary says why.

    Raises:
        HypothesisError: If a table lacks a required column, or an effort-like
            dependent variable is negative or infinite.
    """
    plan = default_plan() if plan is None else plan
    everyone = sorted(map(str, pd.unique(trials["participant"]))) if "participant" in trials else []
    out = []
    for h in plan.hypotheses:
        if h.rule == "likert":
            out.append(likert(survey, h, everyone))
            continue
        data = check_trials(trials, h.dv)
        in_phases = data[data["phase"].isin(h.phases)]
        note = dropped_note(int(in_phases[h.dv].isna().sum()), h.dv)
        rule = noninferior if h.rule == "noninferiority" else learning
        out.append(rule(data, h, note, design))
    return out
