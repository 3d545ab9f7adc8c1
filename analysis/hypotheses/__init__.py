"""The hypotheses of the registered analysis plan, evaluated on one run (DESIGN §7, §10).

:func:`evaluate` takes the run's trials table (one row per trial, effort already
computed), optionally its survey table, and the plan
(:class:`analysis.plan.AnalysisPlan`; the default plan when the run has none),
and returns one :class:`HypothesisResult` per hypothesis of the plan, in its
order. Every test runs on participant means of the complete participants (a
participant with a value in every cell of the hypothesis); the effort of a
participant in a phase and condition is the mean over its trials (both tasks
pooled), for H2 over the trials of a retraining round. Trials with a missing
effort are dropped first.

Verdicts (:data:`VERDICTS`): "supported" (every decision test significant after
the plan's correction, and the magnitude criterion met), "not supported",
"not evaluable" (fewer complete participants than the plan's minimum, a model
that did not converge, data missing: the summary says which), "not evidence"
(synthetic survey answers).

- :mod:`~analysis.hypotheses.spec`: :class:`HypothesisResult`, the verdicts, the errors.
- :mod:`~analysis.hypotheses.tables`: participant means, complete participants, effort.
- :mod:`~analysis.hypotheses.decision`: margin contrasts, the rule, the Holm correction.
- :mod:`~analysis.hypotheses.noninferior`: H1 and H3.
- :mod:`~analysis.hypotheses.learning`: H2.
- :mod:`~analysis.hypotheses.likert`: the survey.
- :mod:`~analysis.hypotheses.wording`: the summaries' sentences.
- :mod:`~analysis.hypotheses.evaluation`: :func:`evaluate`.
"""

from __future__ import annotations

from analysis.hypotheses.evaluation import evaluate
from analysis.hypotheses.likert import SURVEY_NEEDS
from analysis.hypotheses.spec import VERDICTS, HypothesisError, HypothesisResult, NotEvaluable
from analysis.hypotheses.tables import TRIAL_NEEDS, effort_table

__all__ = [
    "SURVEY_NEEDS",
    "TRIAL_NEEDS",
    "VERDICTS",
    "HypothesisError",
    "HypothesisResult",
    "NotEvaluable",
    "effort_table",
    "evaluate",
]
