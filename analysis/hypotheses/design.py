"""The planned design a run is counted against: participants and kept trials per cell.

A verdict counts completeness against what was planned, not against what happens to
be in the table: a participant is complete in a cell (phase, condition) only with as
many kept trials with a value as the protocol schedules there (``trials_per_task``
times the phase's tasks), and the number of complete participants is told against
the planned number, so absent participants are visible.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from analysis.hypotheses.spec import HypothesisError


@dataclass(frozen=True)
class Design:
    """What the protocol planned.

    Attributes:
        participants: Planned number of participants.
        tasks: Each phase's tasks, by phase name.
        trials_per_task: Each phase's trials per task and condition, by phase name.
    """

    participants: int
    tasks: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    trials_per_task: Mapping[str, int] = field(default_factory=dict)

    def planned(self, phase: str, task: str | None = None) -> int | None:
        """Kept trials planned per participant and condition in ``phase`` (of one task).

        None when the design does not know the phase.
        """
        if phase not in self.trials_per_task:
            return None
        k = self.trials_per_task[phase]
        return k if task is not None else k * len(self.tasks.get(phase, ()))

    @classmethod
    def from_protocol(cls, protocol: Mapping[str, Any], participants: object = None) -> Design:
        """The design of a resolved protocol (``meta.json``'s ``protocol``).

        Args:
            protocol: The resolved protocol mapping.
            participants: The planned count if recorded apart (``meta.json``'s
                ``participants``); else the protocol's simulated count.

        A phase without ``tasks`` or ``trials_per_task`` (a partial protocol, as tests
        write) is left out: its trials are then not counted against a plan.

        Raises:
            HypothesisError: If a phase is malformed, or no participant count is known.
        """
        tasks: dict[str, tuple[str, ...]] = {}
        per_task: dict[str, int] = {}
        for i, phase in enumerate(protocol.get("phases") or []):
            if not isinstance(phase, Mapping) or "name" not in phase:
                raise HypothesisError(f"protocol.phases.{i}: expected a phase with a name")
            if "tasks" not in phase or "trials_per_task" not in phase:
                continue  # a partial protocol: this phase's trials are not counted
            try:
                name = str(phase["name"])
                tasks[name] = tuple(str(t) for t in phase["tasks"])
                per_task[name] = int(phase["trials_per_task"])
            except (TypeError, ValueError) as exc:
                raise HypothesisError(
                    f"protocol.phases.{i}: tasks must be a list and trials_per_task an "
                    f"integer ({exc})"
                ) from None
        count = participants
        if count is None:
            simulated = (protocol.get("participants") or {}).get("simulated") or {}
            count = simulated.get("count")
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise HypothesisError(
                f"the planned number of participants is unknown or invalid ({count!r}): "
                "meta.json needs participants, or the protocol participants.simulated.count"
            )
        return cls(count, tasks, per_task)
