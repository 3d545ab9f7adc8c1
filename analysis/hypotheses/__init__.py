"""The paper's hypotheses H1-H3 and the Likert survey, evaluated on one run (DESIGN §10).

:func:`evaluate` takes the run's trials table (one row per trial, effort already
computed) and optionally its survey table, and returns one
:class:`HypothesisResult` per hypothesis, always in the order H1, H2, H3, Likert.
Every test runs on participant means (n = participants): the effort of a
participant in a phase and condition is the mean over its trials (both tasks
pooled; effort is already normalized per task), and for H2 the mean over the
trials of a retraining round. Trials with a missing effort are dropped first.

Decision rules (Holm correction within each hypothesis' family of tests):

- H1: the learned assistant is non-inferior to Bayes (margin ``spec.margin``)
  and both are below No Assist (one-sided paired tests).
- H2: the assistant's effort falls over the retraining rounds (negative
  mixed-model slope, or last round below the first) and its last round is below
  No Assist; the rm-ANOVA/Friedman omnibus is reported alongside.
- H3: the assistant trained on all data is non-inferior to the one trained on the
  task's data, and both are below No Assist.
- Likert: every scale lies significantly above the neutral point.

A hypothesis whose data are missing from the run is not supported, with a

- :mod:`~analysis.hypotheses.spec`: :class:`HypothesisSpec`, :class:`HypothesisResult`.
- :mod:`~analysis.hypotheses.tables`: participant means, the effort table.
- :mod:`~analysis.hypotheses.noninferior`: H1 and H3.
- :mod:`~analysis.hypotheses.learning`: H2.
- :mod:`~analysis.hypotheses.likert`: the survey.
- :mod:`~analysis.hypotheses.wording`: the summaries' sentences.
- :mod:`~analysis.hypotheses.evaluation`: :func:`evaluate`.
"""

from __future__ import annotations

from analysis.hypotheses.evaluation import evaluate
from analysis.hypotheses.likert import SURVEY_NEEDS
from analysis.hypotheses.spec import HypothesisError, HypothesisResult, HypothesisSpec
from analysis.hypotheses.tables import TRIAL_NEEDS, effort_table

__all__ = [
    "SURVEY_NEEDS",
    "TRIAL_NEEDS",
    "HypothesisError",
    "HypothesisResult",
    "HypothesisSpec",
    "effort_table",
    "evaluate",
]
