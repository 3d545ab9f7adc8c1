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

Optional at the top: ``return_bar: {ratio: 1.1, success: 0.95}`` (the variants
section's round-1 bar, :class:`~analysis.plan.model.ReturnBar`; written out only when
it differs from its default).

Optional per hypothesis: ``success: {margin: 0.1, reason: "..."}`` (the co-primary
success criterion, :mod:`analysis.hypotheses.success`) and, for a noninferiority rule,
``also: {kind: ratio, value: 1.5, reason: "..."}`` (a second margin it must pass too).

Keys left out take the defaults of :class:`~analysis.plan.model.HypothesisPlan`;
:func:`plan_to_mapping` writes every key, and :func:`plan_sha256` hashes that
full form, so a plan with its defaults written out and one without hash the same.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from typing import Any

from analysis.plan.model import AnalysisPlan, HypothesisPlan, Margin, PlanError, ReturnBar

_TOP = ("hypotheses", "return_bar")
_ENTRY = (
    "rule",
    "phase",
    "noassist_phase",
    "conditions",
    "dv",
    "test",
    "sidedness",
    "alpha",
    "correction",
    "margin",
    "sensitivity",
    "magnitude",
    "min_complete",
    "trend",
    "rounds",
    "neutral",
    "success",
    "also",
)
_STRINGS = ("rule", "phase", "noassist_phase", "dv", "test", "sidedness", "correction", "trend")


def _mapping(value: Any, known: tuple[str, ...], *path: str | int) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise PlanError(f"expected a mapping, got a {type(value).__name__}", *path)
    for key in value:
        if key not in known:
            raise PlanError(f"unknown key {key!r} (known: {', '.join(known)})", *path)
    return value


def _string(value: Any, *path: str | int) -> str:
    if not isinstance(value, str):
        raise PlanError(f"expected a string, got {value!r}", *path)
    return value


def _number(value: Any, *path: str | int) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PlanError(f"expected a number, got {value!r}", *path)
    if not math.isfinite(float(value)):
        raise PlanError(f"expected a finite number, got {value!r}", *path)
    return float(value)


def _integer(value: Any, *path: str | int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise PlanError(f"expected an integer, got {value!r}", *path)
    return int(value)


def _reason(value: Any, *path: str | int) -> str:
    text = _string(value, *path)
    if not text.strip():
        raise PlanError("the reason must not be empty", *path)
    return text


def _margin(data: Any, *path: str | int) -> Margin:
    m = _mapping(data, ("kind", "value", "reason"), *path)
    for key in ("kind", "value", "reason"):
        if key not in m:
            raise PlanError(f"missing required key {key!r}", *path)
    return Margin(
        _string(m["kind"], *path, "kind"),
        _number(m["value"], *path, "value"),
        _reason(m["reason"], *path, "reason"),
    )


def _entry(name: str, data: Any) -> HypothesisPlan:
    where = ("hypotheses", name)
    entry = _mapping(data, _ENTRY, *where)
    if "rule" not in entry:
        raise PlanError("missing required key 'rule'", *where)
    kwargs: dict[str, Any] = {"name": name}
    for key in _STRINGS:
        if key in entry:
            kwargs[key] = _string(entry[key], *where, key)
    if "conditions" in entry:
        conditions = _mapping(
            entry["conditions"], ("new", "reference", "noassist"), *where, "conditions"
        )
        for key, value in conditions.items():
            kwargs[key] = _string(value, *where, "conditions", key)
    if "alpha" in entry:
        kwargs["alpha"] = _number(entry["alpha"], *where, "alpha")
    for key, field_name in (("margin", "margin"), ("also", "also_margin")):
        if key in entry:
            kwargs[field_name] = _margin(entry[key], *where, key)
    if "sensitivity" in entry:
        values = entry["sensitivity"]
        if not isinstance(values, list):
            raise PlanError("expected a list of margin values", *where, "sensitivity")
        kwargs["sensitivity"] = tuple(
            _number(v, *where, "sensitivity", i) for i, v in enumerate(values)
        )
    if "magnitude" in entry:
        m = _mapping(entry["magnitude"], ("min_reduction", "reason"), *where, "magnitude")
        kwargs["min_reduction"] = _number(m.get("min_reduction", 0.0), *where, "magnitude")
        kwargs["min_reduction_reason"] = _string(m.get("reason", ""), *where, "magnitude", "reason")
    if "min_complete" in entry:
        m = _mapping(entry["min_complete"], ("n", "reason"), *where, "min_complete")
        if "n" not in m:
            raise PlanError("missing required key 'n'", *where, "min_complete")
        kwargs["min_complete"] = _integer(m["n"], *where, "min_complete", "n")
        kwargs["min_complete_reason"] = _string(m.get("reason", ""), *where, "min_complete")
    if "rounds" in entry:
        m = _mapping(entry["rounds"], ("size", "count"), *where, "rounds")
        if "size" in m:
            kwargs["round_size"] = _integer(m["size"], *where, "rounds", "size")
        if "count" in m:
            kwargs["n_rounds"] = _integer(m["count"], *where, "rounds", "count")
    if "neutral" in entry:
        kwargs["neutral"] = _number(entry["neutral"], *where, "neutral")
    if "success" in entry:
        m = _mapping(entry["success"], ("margin", "reason"), *where, "success")
        for key in ("margin", "reason"):
            if key not in m:
                raise PlanError(f"missing required key {key!r}", *where, "success")
        kwargs["success_margin"] = _number(m["margin"], *where, "success", "margin")
        kwargs["success_reason"] = _reason(m["reason"], *where, "success", "reason")
    plan = HypothesisPlan(**kwargs)
    try:
        plan.check()
    except PlanError as err:
        raise PlanError(err.reason, *where, *err.path) from None
    return plan


def plan_from_mapping(data: Any, source: str = "protocol") -> AnalysisPlan:
    """Validate an ``analysis:`` mapping into an :class:`AnalysisPlan`.

    Args:
        data: The mapping (see the module docstring).
        source: Where it came from, kept on the plan.

    Raises:
        PlanError: Naming the key path below ``analysis`` and the reason.
    """
    top = _mapping(data, _TOP)
    entries = top.get("hypotheses")
    if entries is None:
        raise PlanError("missing required key 'hypotheses'")
    entries = _mapping(
        entries, tuple(entries) if isinstance(entries, Mapping) else (), "hypotheses"
    )
    if not entries:
        raise PlanError("expected at least one hypothesis, got none", "hypotheses")
    return AnalysisPlan(
        tuple(_entry(_string(name, "hypotheses"), e) for name, e in entries.items()),
        source,
        _return_bar(top.get("return_bar", {})),
    )


def _return_bar(data: Any) -> ReturnBar:
    m = _mapping(data, ("ratio", "success"), "return_bar")
    return ReturnBar(**{key: _number(value, "return_bar", key) for key, value in m.items()})


def _hypothesis_mapping(h: HypothesisPlan) -> dict[str, Any]:
    out: dict[str, Any] = {
        "rule": h.rule,
        "phase": h.phase,
        "noassist_phase": h.noassist_phase,
        "conditions": {"new": h.new, "reference": h.reference, "noassist": h.noassist},
        "dv": h.dv,
        "test": h.test,
        "sidedness": h.sidedness,
        "alpha": h.alpha,
        "correction": h.correction,
        "margin": None
        if h.margin is None
        else {"kind": h.margin.kind, "value": h.margin.value, "reason": h.margin.reason},
        "sensitivity": list(h.sensitivity),
        "magnitude": {"min_reduction": h.min_reduction, "reason": h.min_reduction_reason},
        "min_complete": {"n": h.min_complete, "reason": h.min_complete_reason},
        "trend": h.trend,
        "rounds": {"size": h.round_size, "count": h.n_rounds},
        "neutral": h.neutral,
    }
    if out["margin"] is None:
        del out["margin"]
    if h.also_margin is not None:  # written only when set: older plans hash as before
        m = h.also_margin
        out["also"] = {"kind": m.kind, "value": m.value, "reason": m.reason}
    if h.success_margin is not None:
        out["success"] = {"margin": h.success_margin, "reason": h.success_reason}
    return out


def plan_to_mapping(plan: AnalysisPlan) -> dict[str, Any]:
    """The plan with every key written out (what a protocol's ``analysis:`` may hold).

    The return bar is written only when it differs from its default, so plans made
    before it was part of the plan keep their sha256.
    """
    out: dict[str, Any] = {"hypotheses": {h.name: _hypothesis_mapping(h) for h in plan.hypotheses}}
    if plan.return_bar != ReturnBar():
        out["return_bar"] = {"ratio": plan.return_bar.ratio, "success": plan.return_bar.success}
    return out


def plan_sha256(plan: AnalysisPlan) -> str:
    """SHA-256 of the plan's full mapping as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(plan_to_mapping(plan), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
