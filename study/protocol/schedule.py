"""The order a participant runs a phase in: condition orders (Latin square) and the trials.

A phase's conditions run in the participant's condition order
(:func:`condition_order`: a row of a balanced Latin square over participants
when counterbalanced, else as listed); within a condition every task runs
``trials_per_task`` times, arranged by the phase's ``order``
(:func:`trial_schedule`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from study.errors import UsageError
from study.protocol.schema import Phase


def balanced_latin_square(n: int) -> list[list[int]]:
    """Williams design over ``n`` conditions: rows are condition orders.

    Every condition appears once per position in each square; for even ``n``
    every ordered pair of neighbours appears exactly once. For odd ``n`` the
    square is followed by its mirror (2n rows), so every ordered pair of
    neighbours appears exactly twice (``n = 1``: a single row).

    Raises:
        UsageError: For ``n < 1``.
    """
    if n < 1:
        raise UsageError(f"balanced_latin_square needs n >= 1, got {n}")
    first, low, high = [0], 1, n - 1
    while len(first) < n:
        first.append(low)
        low += 1
        if len(first) < n:
            first.append(high)
            high -= 1
    rows = [[(c + r) % n for c in first] for r in range(n)]
    if n % 2 == 1 and n > 1:
        rows += [row[::-1] for row in rows]
    return rows


def condition_order(phase: Phase, participant_index: int, counterbalance: bool) -> list[str]:
    """The order in which a participant runs a phase's conditions.

    Args:
        phase: The phase.
        participant_index: 0-based position of the participant in the study.
        counterbalance: Use row ``participant_index`` (cyclically) of the
            balanced Latin square; else the listed order.
    """
    if participant_index < 0:
        raise UsageError(f"participant_index must be >= 0, got {participant_index}")
    conditions = list(phase.conditions)
    if not counterbalance or len(conditions) == 1:
        return conditions
    rows = balanced_latin_square(len(conditions))
    return [conditions[k] for k in rows[participant_index % len(rows)]]


def trial_schedule(
    phase: Phase, conditions_order: Sequence[str], rng: np.random.Generator
) -> list[tuple[str, str, int]]:
    """Every trial of a phase for one participant, in the order run.

    Args:
        phase: The phase.
        conditions_order: The phase's conditions in this participant's order
            (:func:`condition_order`).
        rng: Used by ``random`` order only: one permutation of the condition's
            trials per condition, drawn in condition order.

    Returns:
        ``(condition, task, repetition)`` tuples; a task's repetitions count
        0, 1, ... in the order they are run.

    Raises:
        UsageError: If ``conditions_order`` is not a permutation of the phase's conditions.
    """
    if sorted(conditions_order) != sorted(phase.conditions):
        raise UsageError(
            f"conditions_order {list(conditions_order)} is not an order of "
            f"phase {phase.name!r}'s conditions {list(phase.conditions)}"
        )
    n = phase.trials_per_task
    out: list[tuple[str, str, int]] = []
    for condition in conditions_order:
        if phase.order == "alternating":
            tasks = [task for _ in range(n) for task in phase.tasks]
        else:
            tasks = [task for task in phase.tasks for _ in range(n)]
            if phase.order == "random":
                tasks = [tasks[k] for k in rng.permutation(len(tasks))]
        seen: dict[str, int] = {}
        for task in tasks:
            out.append((condition, task, seen.get(task, 0)))
            seen[task] = seen.get(task, 0) + 1
    return out
