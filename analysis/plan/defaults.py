"""The default plan: the one protocols/paper.yaml writes out, and the one a run without a plan gets.

A run recorded before plans were part of the protocol has none in its
``meta.json``; it is analysed with :func:`default_plan` and the report says so.
"""

from __future__ import annotations

from analysis.plan.decisions import LearningRule, LikertRule, NoninferiorityRule
from analysis.plan.hypothesis import AnalysisPlan, HypothesisPlan
from analysis.plan.model import Magnitude, Margin, Rounds, SuccessCriterion

_SUCCESS = (
    "effort alone rewards an assistant that fails (a failed trial's effort stops at the "
    "timeout): losing more than 15 percentage points of success is a harm no effort saving "
    "makes up for; with 60 trials a cell and rates near 0.9 the bound lies about 11 points "
    "below the observed difference, so a 10-point margin would fail equal rates half the time"
)

_COMPLETE = (
    "10 participants are planned; at most 2 may be incomplete, and the sensitivity "
    "Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)"
)

H1 = HypothesisPlan(
    name="H1",
    decision=NoninferiorityRule(
        margin=Margin(
            "share",
            0.2,
            "the paper claims Ours performs similarly to Bayes: Ours must keep at least 80 % "
            "of the effort Bayes saves over No Assist; a share of the reference's benefit "
            "scales with how much help there is to lose, a fixed number of effort units does not",
        ),
        sensitivity=(0.1, 0.3, 0.5),
        magnitude=Magnitude(
            reason="the claim is parity with Bayes; below No Assist is its premise"
        ),
        success=SuccessCriterion(0.15, _SUCCESS),
        also=Margin(
            "ratio",
            1.5,
            "a share of Bayes's benefit is lenient when Bayes helps a lot: at Bayes 0.093 and "
            "No Assist 0.84 it lets Ours need 0.245, 2.6 times Bayes's effort; Ours must also "
            "stay below 1.5 times Bayes's effort, which that case fails (0.245 > 0.14)",
        ),
    ),
    phase="known",
    noassist_phase="known_demos",
    new="sari",
    reference="bayes",
    min_complete=8,
    min_complete_reason=_COMPLETE,
)

H2 = HypothesisPlan(
    name="H2",
    decision=LearningRule(
        margin=Margin(
            "ratio",
            1.2,
            "on the first encounter with a new task the robot should return control: round 1 "
            "may cost at most 20 % more effort than No Assist",
        ),
        sensitivity=(1.1, 1.3, 1.5),
        magnitude=Magnitude(
            0.2,
            "the paper claims meaningful assistance after retraining: round 3 must need at "
            "least 20 % less effort than No Assist, tested (round 3 - 0.8 No Assist < 0), "
            "not read off a point estimate",
        ),
        success=SuccessCriterion(0.15, _SUCCESS),
        trend="slopes",
        rounds=Rounds(size=3, count=3),
    ),
    phase="learn",
    noassist_phase="learn",
    new="sari",
    min_complete=8,
    min_complete_reason=_COMPLETE,
)

H3 = HypothesisPlan(
    name="H3",
    decision=NoninferiorityRule(
        margin=Margin(
            "ratio",
            1.2,
            "both assistants leave little effort to the participant, so a share of the benefit "
            "over No Assist would allow large relative increases: Ours (all) may need at most "
            "20 % more effort than Ours (task)",
        ),
        sensitivity=(1.1, 1.5, 2.0),
        magnitude=Magnitude(
            reason="the claim is parity of the two models; below No Assist is its premise"
        ),
        success=SuccessCriterion(0.15, _SUCCESS),
    ),
    phase="revisit",
    noassist_phase="revisit",
    new="sari_all",
    reference="sari_task",
    min_complete=8,
    min_complete_reason=_COMPLETE,
)

LIKERT = HypothesisPlan(
    name="Likert",
    decision=LikertRule(neutral=4.0),
    test="wilcoxon",
    min_complete=8,
    min_complete_reason=_COMPLETE,
)


def default_plan() -> AnalysisPlan:
    """The plan of the paper's study (H1, H2, H3, Likert), as protocols/paper.yaml states it."""
    return AnalysisPlan((H1, H2, H3, LIKERT), source="default")
