"""The plan's generic builder: nested dataclasses from mappings and back, checked, with paths."""

from __future__ import annotations

import pytest

from analysis.plan import (
    LearningRule,
    Margin,
    NoninferiorityRule,
    PlanError,
    Rounds,
    default_plan,
    plan_from_mapping,
    plan_to_mapping,
)
from analysis.plan.build import build, unbuild


def test_every_rule_reads_back_what_it_writes() -> None:
    plan = default_plan()
    again = plan_from_mapping(plan_to_mapping(plan))
    assert again == plan
    assert [type(h.decision) for h in again.hypotheses][:2] == [NoninferiorityRule, LearningRule]


def test_a_nested_value_keeps_its_defaults_and_its_path() -> None:
    rule = build(
        LearningRule,
        {"margin": {"kind": "ratio", "value": 1.3, "reason": "r"}, "rounds": {"size": 2}},
    )
    assert rule.rounds == Rounds(size=2, count=3) and rule.margin == Margin("ratio", 1.3, "r")
    assert unbuild(rule)["rounds"] == {"size": 2, "count": 3}
    assert "success" not in unbuild(rule)  # None is left out
    with pytest.raises(PlanError, match=r"^H2\.rounds\.count: expected an integer, got 2\.5$"):
        build(LearningRule, {**unbuild(rule), "rounds": {"count": 2.5}}, ("H2",))
    with pytest.raises(PlanError, match=r"^H2\.rounds: need round_size >= 1 and n_rounds >= 2"):
        build(LearningRule, {**unbuild(rule), "rounds": {"count": 1}}, ("H2",))
    with pytest.raises(PlanError, match=r"^H2: missing required key 'margin'$"):
        build(LearningRule, {}, ("H2",))


def _h1(**changes: object) -> dict[str, object]:
    mapping = plan_to_mapping(default_plan())
    h1 = {**mapping["hypotheses"]["H1"], **changes}
    return {"hypotheses": {"H1": h1}}


def test_keys_of_another_rule_are_read_only_at_the_values_the_full_form_writes() -> None:
    assert plan_from_mapping(_h1(neutral=4, trend="slopes")) == plan_from_mapping(_h1())
    with pytest.raises(PlanError, match=r"H1\.neutral: a noninferiority hypothesis takes no "):
        plan_from_mapping(_h1(neutral=5.0))
    with pytest.raises(PlanError, match=r"H1\.rounds: a noninferiority hypothesis takes no "):
        plan_from_mapping(_h1(rounds={"size": 2}))
    h2 = plan_to_mapping(default_plan())["hypotheses"]["H2"]
    also = {"kind": "ratio", "value": 1.5, "reason": "r"}
    with pytest.raises(PlanError, match=r"H2\.also: a learning hypothesis takes no also"):
        plan_from_mapping({"hypotheses": {"H2": {**h2, "also": also}}})


def test_a_sensitivity_value_outside_the_margins_range_is_refused_at_its_index() -> None:
    with pytest.raises(PlanError, match=r"H1\.sensitivity\.1\.value: a share margin must lie"):
        plan_from_mapping(_h1(sensitivity=[0.1, 1.5]))
    with pytest.raises(PlanError, match=r"H1\.sensitivity: expected a list, got 0\.1"):
        plan_from_mapping(_h1(sensitivity=0.1))
