"""The entry point: :func:`evaluate` tests H1, H2, H3 and the Likert survey on one run."""

from __future__ import annotations

import pandas as pd

from analysis.hypotheses.learning import h2
from analysis.hypotheses.likert import likert
from analysis.hypotheses.noninferior import h1, h3
from analysis.hypotheses.spec import HypothesisResult, HypothesisSpec
from analysis.hypotheses.tables import check_trials
from analysis.hypotheses.wording import dropped_note


def evaluate(
    trials: pd.DataFrame,
    survey: pd.DataFrame | None = None,
    *,
    spec: HypothesisSpec = HypothesisSpec(),  # noqa: B008 - frozen, so a safe default
) -> list[HypothesisResult]:
    """Evaluate H1, H2, H3 and the Likert survey on one run.

    Args:
        trials: One row per trial with at least ``participant, phase, condition,
            repetition`` and ``spec.dv``.
        survey: One row per answer (``participant, scale, item, value``, optionally
            ``synthetic``), or None.
        spec: Phase and condition names and decision parameters.

    Returns:
        ``[H1, H2, H3, Likert]``; a hypothesis whose data are missing is not supported
        and its summary says what is missing.

    Raises:
        HypothesisError: If a table lacks a required column.
    """
    data = check_trials(trials, spec.dv)
    n_nan = data.groupby("phase", sort=False)[spec.dv].apply(lambda s: int(s.isna().sum()))

    def note(*phases: str) -> str:
        return dropped_note(sum(int(n_nan.get(p, 0)) for p in phases), spec.dv)

    return [
        h1(data, spec, note(spec.demos_phase, spec.known_phase)),
        h2(data, spec, note(spec.learn_phase)),
        h3(data, spec, note(spec.revisit_phase)),
        likert(survey, spec),
    ]
