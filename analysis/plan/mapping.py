"""The plan as plain data: read from a protocol's ``analysis:`` mapping, written back, hashed.

The mapping (as YAML writes it)::

    hypotheses:
      H1:
        rule: noninferiority
        phase: known
        noassist_phase: known_demos
        conditions: {new: sari, reference: bayes, noassist: noassist}
        dv: effort
        test: t
        sidedness: one-sided
        alpha: 0.025
        correction: holm
        margin: {kind: share, value: 0.2, reason: "..."}
        sensitivity: [0.1, 0.3, 0.5]
        magnitude: {min_reduction: 0.0, reason: "..."}
        min_complete: {n: 8, reason: "..."}
      H2: {rule: learning, ..., trend: slopes, rounds: {size: 3, count: 3}}
      Likert: {rule: likert, ..., neutral: 4}
    return_bar: {ratio: 1.1, success: 0.95}

A hypothesis' keys are its :class:`~analysis.plan.hypothesis.HypothesisPlan`
fields and, beside them, its ``rule:``'s fields
(:mod:`analysis.plan.decisions`); both are read by the generic builder
(:mod:`analysis.plan.build`). Optional per rule: ``success: {margin: 0.1,
reason: "..."}`` (the co-primary success criterion) and, for a noninferiority
rule, ``also: {kind: ratio, value: 1.5, reason: "..."}`` (a second margin).

Keys left out take the defaults. :func:`plan_to_mapping` writes every key and
:func:`plan_sha256` hashes that full form, so a plan with its defaults written
out and one without hash the same. The full form has always held ``sensitivity``,
``magnitude``, ``trend``, ``rounds`` and ``neutral`` for every rule, so they are
still written at their old defaults where a rule has no such field (and read
back only at those values), and ``return_bar`` only when it differs from its
default: plans written before keep their sha256.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any

from analysis.plan.build import build, keys_of, mapping_of, unbuild
from analysis.plan.decisions import DECISIONS, RULES, Decision
from analysis.plan.hypothesis import AnalysisPlan, HypothesisPlan
from analysis.plan.model import Magnitude, PlanError, ReturnBar, Rounds

_TOP = ("hypotheses", "return_bar")

_LEGACY: Mapping[str, Any] = {
    "sensitivity": [],
    "magnitude": unbuild(Magnitude()),
    "trend": "slopes",
    "rounds": unbuild(Rounds()),
    "neutral": 4.0,
}
"""Keys the full form writes for every rule, at these values where the rule lacks them."""

_OWN = ("rule", *keys_of(HypothesisPlan))
"""A hypothesis' own keys (the others are its rule's)."""

_ORDER = (
    *("rule", "phase", "noassist_phase", "conditions", "dv", "test", "sidedness", "alpha"),
    *("correction", "margin", "sensitivity", "magnitude", "min_complete", "trend", "rounds"),
    *("neutral", "also", "success"),
)
"""The order the written form has always listed a hypothesis' keys in (any other key follows)."""


def _entry(name: str, data: Any) -> HypothesisPlan:
    where = ("hypotheses", name)
    every = ("rule", *keys_of(HypothesisPlan), *(k for d in DECISIONS.values() for k in keys_of(d)))
    entry = mapping_of(data, tuple(dict.fromkeys(every)), *where)
    if "rule" not in entry:
        raise PlanError("missing required key 'rule'", *where)
    rule = entry["rule"]
    if rule not in DECISIONS:
        known = ", ".join(RULES)
        raise PlanError(f"unknown rule {rule!r} (known: {known})", *where, "rule")
    kind = DECISIONS[rule]
    own = keys_of(kind)
    for key, value in entry.items():
        if key in own or key in _OWN:
            continue
        if key not in _LEGACY or not _plain_equal(key, value):
            owners = ", ".join(r for r, d in DECISIONS.items() if key in keys_of(d))
            raise PlanError(f"a {rule} hypothesis takes no {key} (a {owners} rule's)", *where, key)
    decision = build(kind, {k: v for k, v in entry.items() if k in own}, where)
    fields = {k: v for k, v in entry.items() if k in _OWN and k != "rule"}
    return build(HypothesisPlan, fields, where, name=name, decision=decision)


def _plain_equal(key: str, value: Any) -> bool:
    """Whether ``value`` of a key the rule lacks is the value the full form writes for it."""
    default = _LEGACY[key]
    if isinstance(default, dict) and isinstance(value, Mapping):
        return {**default, **value} == default
    if isinstance(default, list) and isinstance(value, list | tuple):
        return list(value) == default
    return bool(value == default)


def plan_from_mapping(data: Any, source: str = "protocol") -> AnalysisPlan:
    """Validate an ``analysis:`` mapping into an :class:`AnalysisPlan`.

    Args:
        data: The mapping (see the module docstring).
        source: Where it came from, kept on the plan.

    Raises:
        PlanError: Naming the key path below ``analysis`` and the reason.
    """
    top = mapping_of(data, _TOP)
    entries = top.get("hypotheses")
    if entries is None:
        raise PlanError("missing required key 'hypotheses'")
    if not isinstance(entries, Mapping):
        raise PlanError(f"expected a mapping, got a {type(entries).__name__}", "hypotheses")
    if not entries:
        raise PlanError("expected at least one hypothesis, got none", "hypotheses")
    hypotheses = []
    for name, entry in entries.items():
        if not isinstance(name, str):
            raise PlanError(f"expected a string, got {name!r}", "hypotheses")
        hypotheses.append(_entry(name, entry))
    bar = build(ReturnBar, top.get("return_bar", {}), ("return_bar",))
    return AnalysisPlan(tuple(hypotheses), source, bar)


def _hypothesis_mapping(h: HypothesisPlan) -> dict[str, Any]:
    decision: Decision = h.decision
    written = {"rule": h.rule, **unbuild(h), **unbuild(decision)}
    for key, value in _LEGACY.items():
        written.setdefault(key, value)
    ordered = {key: written.pop(key) for key in _ORDER if key in written}
    return {**ordered, **written}


def plan_to_mapping(plan: AnalysisPlan) -> dict[str, Any]:
    """The plan with every key written out (what a protocol's ``analysis:`` may hold)."""
    out: dict[str, Any] = {"hypotheses": {h.name: _hypothesis_mapping(h) for h in plan.hypotheses}}
    if plan.return_bar != ReturnBar():
        out["return_bar"] = unbuild(plan.return_bar)
    return out


def plan_sha256(plan: AnalysisPlan) -> str:
    """SHA-256 of the plan's full mapping as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(plan_to_mapping(plan), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
