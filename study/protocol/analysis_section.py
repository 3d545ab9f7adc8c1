"""The protocol's ``analysis:`` section: the registered analysis plan, validated on load.

The section is an :mod:`analysis.plan` mapping; :func:`check_section` validates
it (every key path below ``analysis``), and :func:`check_against_phases` checks
that every hypothesis names phases and conditions the protocol runs. The
section is stored in its full form (every key written out), so the resolved
protocol in a run's ``meta.json`` holds the whole plan and its sha256 is the
plan's (:func:`analysis.plan.plan_sha256`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from analysis.plan import AnalysisPlan, PlanError, plan_from_mapping, plan_to_mapping
from study.protocol.errors import Problem


class _PhaseLike(Protocol):
    @property
    def name(self) -> str: ...

    @property
    def conditions(self) -> Sequence[str]: ...


def check_section(value: Any) -> dict[str, Any]:
    """The ``analysis:`` mapping validated and written out in full.

    Raises:
        Problem: With the key path below ``analysis`` and the reason.
    """
    try:
        plan = plan_from_mapping(value)
    except PlanError as err:
        raise Problem(err.reason, *err.path) from None
    return plan_to_mapping(plan)


def check_against_phases(plan: AnalysisPlan, phases: Sequence[_PhaseLike]) -> None:
    """Refuse a plan that names a phase or condition the protocol does not run.

    The number of rounds is not checked against the phase's trials: an override
    may shorten a phase, and H2 then reads "not evaluable" (rounds missing).

    Raises:
        Problem: With the key path from the protocol's top.
    """
    by_name: Mapping[str, _PhaseLike] = {p.name: p for p in phases}
    known = ", ".join(by_name)
    for h in plan.hypotheses:
        if h.rule == "likert":
            continue
        where = ("analysis", "hypotheses", h.name)
        for key in ("phase", "noassist_phase"):
            name = getattr(h, key)
            if name and name not in by_name:
                raise Problem(
                    f"unknown phase {name!r} (phases: {known}); a protocol whose phases "
                    "changed needs its analysis plan changed too (or analysis: null)",
                    *where,
                    key,
                )
        phase = by_name[h.phase]
        na_phase = by_name[h.noassist_phase or h.phase]
        for key, condition, in_phase in (
            ("new", h.new, phase),
            ("reference", h.reference, phase),
            ("noassist", h.noassist, na_phase),
        ):
            if condition and condition not in in_phase.conditions:
                raise Problem(
                    f"condition {condition!r} is not run in phase {in_phase.name!r} "
                    f"(conditions: {', '.join(in_phase.conditions)})",
                    *where,
                    "conditions",
                    key,
                )
