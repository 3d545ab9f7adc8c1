"""Which analysis plan a report uses: the registered one, another (a deviation), or the default.

The registered plan is the ``analysis`` section of the protocol stored in the
run's ``meta.json`` (its sha256 under ``plan_sha256``). ``sari report RUN
--plan other.yaml`` analyses with another plan: the report marks that as a
deviation unless the other plan's sha256 equals the registered one. A run
recorded before plans were part of the protocol has none: it is analysed with
:func:`analysis.plan.default_plan` and the report says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analysis.layout import JOURNAL
from analysis.load import Run
from analysis.plan import (
    AnalysisPlan,
    default_plan,
    load_plan_file,
    plan_from_mapping,
    plan_sha256,
)
from analysis.plan.identity import hash_deviations, read_header


@dataclass(frozen=True)
class PlanChoice:
    """The plan a report analyses with, and how it relates to the registered one.

    Attributes:
        plan: The plan used.
        sha256: Its sha256.
        registered_sha256: The registered plan's sha256 (None when the run has none).
        deviation: Whether the plan used is not the registered one, or what the run
            registered cannot be verified (see ``integrity``).
        note: What the report says about the plan, in words.
        integrity: How ``meta.json`` differs from the hashes journaled when the run
            started, one sentence each (empty: it matches).
    """

    plan: AnalysisPlan
    sha256: str
    registered_sha256: str | None
    deviation: bool
    note: str
    integrity: tuple[str, ...] = ()

    def record(self) -> dict[str, Any]:
        """The ``plan`` object of ``stats.json``."""
        return {
            "sha256": self.sha256,
            "registered_sha256": self.registered_sha256,
            "source": self.plan.source,
            "deviation": self.deviation,
            "note": self.note,
            "integrity": list(self.integrity),
        }

    @property
    def deviations(self) -> list[str]:
        """Every DEVIATION sentence the report puts at its top (empty: none)."""
        out = [f"DEVIATION: {line}" for line in self.integrity]
        if self.note.startswith("DEVIATION") and not self.note.startswith(_UNVERIFIED):
            out.append(self.note)  # another plan than the registered one (--plan)
        return out


def registered_plan(run: Run) -> AnalysisPlan | None:
    """The plan registered with the run's protocol, or None for a run recorded without one.

    Raises:
        PlanError: If the stored plan is invalid.
    """
    section = (run.meta.get("protocol") or {}).get("analysis")
    if section is None:
        return None
    return plan_from_mapping(section, source="registered with the protocol")


def choose_plan(run: Run, other: AnalysisPlan | str | Path | None = None) -> PlanChoice:
    """The plan to analyse ``run`` with.

    Args:
        run: The run.
        other: Another plan (or a YAML file holding one) instead of the registered one.

    Raises:
        PlanError: If ``other`` or the stored plan is invalid.
    """
    choice = _choose(run, other)
    integrity = tuple(hash_deviations(run.meta, read_header(run.folder / JOURNAL)))
    if not integrity:
        return choice
    note = choice.note
    if not note.startswith("DEVIATION"):
        note = f"{_UNVERIFIED}{note}, as meta.json now holds it"
    return PlanChoice(choice.plan, choice.sha256, choice.registered_sha256, True, note, integrity)


_UNVERIFIED = "DEVIATION (meta.json differs from what the run registered): "


def _choose(run: Run, other: AnalysisPlan | str | Path | None) -> PlanChoice:
    registered = registered_plan(run)
    reg_sha = None if registered is None else plan_sha256(registered)
    if other is None:
        if registered is not None:
            return PlanChoice(registered, str(reg_sha), reg_sha, False, "the registered plan")
        plan = default_plan()
        return PlanChoice(
            plan,
            plan_sha256(plan),
            None,
            False,
            "the run's protocol registers no analysis plan (it has no analysis section, or it "
            "was recorded before plans were part of the protocol): it is analysed with the "
            "default plan (analysis.plan.default_plan)",
        )
    plan = other if isinstance(other, AnalysisPlan) else load_plan_file(other)
    sha = plan_sha256(plan)
    if reg_sha is None:
        note = (
            f"DEVIATION: analysed with the plan of {plan.source}; the run registered no plan "
            "(recorded before plans were part of the protocol)"
        )
        return PlanChoice(plan, sha, None, True, note)
    if sha == reg_sha:
        return PlanChoice(plan, sha, reg_sha, False, f"{plan.source}: the registered plan")
    note = (
        f"DEVIATION from the registered plan: analysed with the plan of {plan.source} "
        f"(sha256 {sha[:12]}, registered {reg_sha[:12]})"
    )
    return PlanChoice(plan, sha, reg_sha, True, note)
