"""The registered analysis plan: the model, its defaults, its mapping and sha256 (DESIGN §7).

Light on purpose (standard library and PyYAML only): :mod:`study.protocol` validates a
protocol's ``analysis:`` section with it. The plan is evaluated by
:mod:`analysis.hypotheses`.

- :mod:`~analysis.plan.model`: the vocabularies, :class:`PlanError` and the small
  values (:class:`Margin`, :class:`Magnitude`, :class:`SuccessCriterion`,
  :class:`Rounds`, :class:`ReturnBar`).
- :mod:`~analysis.plan.decisions`: one decision rule per kind
  (:class:`NoninferiorityRule`, :class:`LearningRule`, :class:`LikertRule`).
- :mod:`~analysis.plan.hypothesis`: :class:`HypothesisPlan`, :class:`AnalysisPlan`.
- :mod:`~analysis.plan.build`: dataclasses from nested mappings and back, checked.
- :mod:`~analysis.plan.mapping`: from and to the protocol's mapping, :func:`plan_sha256`.
- :mod:`~analysis.plan.defaults`: :func:`default_plan`.
- :mod:`~analysis.plan.rules`: :func:`decision_rule`, the rule in words.
- :mod:`~analysis.plan.files`: :func:`load_plan_file` (PyYAML).
"""

from __future__ import annotations

from analysis.plan.decisions import (
    DECISIONS,
    RULES,
    Decision,
    LearningRule,
    LikertRule,
    NoninferiorityRule,
)
from analysis.plan.defaults import default_plan
from analysis.plan.files import load_plan_file
from analysis.plan.hypothesis import AnalysisPlan, HypothesisPlan
from analysis.plan.mapping import plan_from_mapping, plan_sha256, plan_to_mapping
from analysis.plan.model import (
    CORRECTIONS,
    MARGIN_KINDS,
    SIDEDNESS,
    TESTS,
    TRENDS,
    Magnitude,
    Margin,
    PlanError,
    ReturnBar,
    Rounds,
    SuccessCriterion,
)
from analysis.plan.rules import decision_rule

__all__ = [
    "CORRECTIONS",
    "DECISIONS",
    "MARGIN_KINDS",
    "RULES",
    "SIDEDNESS",
    "TESTS",
    "TRENDS",
    "AnalysisPlan",
    "Decision",
    "HypothesisPlan",
    "LearningRule",
    "LikertRule",
    "Magnitude",
    "Margin",
    "NoninferiorityRule",
    "PlanError",
    "ReturnBar",
    "Rounds",
    "SuccessCriterion",
    "decision_rule",
    "default_plan",
    "load_plan_file",
    "plan_from_mapping",
    "plan_sha256",
    "plan_to_mapping",
]
