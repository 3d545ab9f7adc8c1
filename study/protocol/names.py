"""The closed vocabularies of a protocol and the validated string types that use them.

Every name a protocol may use (task, condition, style, order, data scope,
input, pseudonym) is checked on load; an unknown one is reported with the
known choices. Condition names come from :mod:`analysis.schema`, tasks from
:mod:`study.trial.tasks`, styles from :mod:`study.people.table`, the pseudonym rule
from :mod:`study.ids`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated

from pydantic import AfterValidator, Field

from analysis.schema import CONDITIONS
from study.ids import is_pseudonym
from study.people.table import STYLES
from study.protocol.errors import Problem
from study.trial.tasks import TASKS

ORDERS = ("blocked", "alternating", "random")
"""How a phase arranges a condition's trials (see :func:`~study.protocol.trial_schedule`)."""

DATA_SCOPES = ("all", "task", "phase")
"""Which recorded interactions a model condition learns from."""

INPUTS = ("joystick", "keyboard")
"""Input devices of real participants."""

PHASE_KINDS = ("study", "practice")
"""Kinds of phase: ``study`` trials are the data; ``practice`` trials are run and recorded
like any other but marked, left out of the analysis and of the assistant's training data."""

GOAL_TASKS = tuple(name for name, task in TASKS.items() if task.kind == "goal")
"""Tasks that are goals to reach (the others are skills)."""

PAPER_SCALES = ("recognize", "replicate", "return", "improve", "prefer")
"""The survey scales of the paper's user study."""


def one_of(kind: str, choices: Sequence[str]) -> AfterValidator:
    """A validator that accepts only ``choices`` and names them when it refuses a value.

    Args:
        kind: What the value is, for the message (``task``, ``condition``...).
        choices: The accepted values.
    """

    def check(value: str) -> str:
        if value not in choices:
            raise Problem(f"unknown {kind} {value!r} (known: {', '.join(choices)})")
        return value

    return AfterValidator(check)


def _goal(value: str) -> str:
    if value not in GOAL_TASKS:
        raise Problem(f"{value!r} is a skill, not a goal (goals: {', '.join(GOAL_TASKS)})")
    return value


def _pseudonym(value: str) -> str:
    if not is_pseudonym(value):
        raise Problem(f"{value!r} is not a pseudonym (expected a code like P07, never a name)")
    return value


TaskName = Annotated[str, one_of("task", tuple(TASKS))]
GoalName = Annotated[str, one_of("task", tuple(TASKS)), AfterValidator(_goal)]
ConditionName = Annotated[str, one_of("condition", tuple(CONDITIONS))]
StyleName = Annotated[str, one_of("style", STYLES)]
OrderName = Annotated[str, one_of("order", ORDERS)]
ScopeName = Annotated[str, one_of("data scope", DATA_SCOPES)]
InputName = Annotated[str, one_of("input", INPUTS)]
PhaseKind = Annotated[str, one_of("phase kind", PHASE_KINDS)]
Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")]
Pseudonym = Annotated[str, AfterValidator(_pseudonym)]
"""A participant's pseudonym (:func:`study.ids.is_pseudonym`)."""
