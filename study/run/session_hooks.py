"""How a session is driven, and the order its phases may run in.

:class:`SessionHooks` decides, before every trial that is not recorded yet,
whether it starts, is skipped (recorded as ``skipped``) or the session stops
(:class:`SessionStopped`), and after it whether it is run again (a redo). The
default runs every trial once, unpaced, as a simulated participant does; a real
session (:mod:`study.session`) lets the experimenter decide.

A phase whose ``requires`` have no trial that ran for the participant is
refused with :class:`PhaseOrderError` (Gymnasium's order enforcement, for
protocols): before anything runs when a phase selection leaves a requirement
out, and at the phase's first trial otherwise.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import pandas as pd

from study.errors import StudyError, UsageError
from study.protocol import Phase, Protocol, Survey

if TYPE_CHECKING:
    from robot.scene import Scene
    from study.trial.display import DisplaySpec
    from study.trial.teleop import Participant


@dataclass(frozen=True)
class TrialInfo:
    """What comes next in a session (shown to the experimenter of a real session).

    Attributes:
        participant: Pseudonym.
        phase: The phase's name.
        trial_id: The trial's id (see :func:`study.run.seeds.trial_id`).
        index: The trial's 0-based position in the phase.
        total: Trials in the phase.
        task: The task.
        condition: The condition.
        repetition: How many times this task and condition came before in the phase.
        attempt: 0, or the redo's number.
    """

    participant: str
    phase: str
    trial_id: str
    index: int
    total: int
    task: str
    condition: str
    repetition: int
    attempt: int


Decision = Literal["start", "skip", "stop"]
"""What :meth:`SessionHooks.before` answers."""


class SessionHooks:
    """How a session is driven: the default runs every trial once, unpaced, no survey.

    A real session (:mod:`study.session`) overrides these to let the
    experimenter start, skip, redo or stop, to pace trials to the wall clock and
    to ask the survey.
    """

    paced: bool = False
    gui: bool = False

    def participant(self, scene: Scene) -> Participant | None:
        """The participant, made once the scene exists (e.g. keyboard input reads its window).

        None: the protocol's simulated participant (or the ``human`` given to the runner).
        """
        return None

    def display(self, info: TrialInfo, phase: Phase) -> DisplaySpec | None:
        """What the window shows during a paced trial (None: the default display)."""
        return None

    def before(self, info: TrialInfo) -> Decision:
        """Before a trial that is not recorded yet: start it, skip it, or stop the session."""
        return "start"

    def after(self, info: TrialInfo, row: Mapping[str, Any]) -> bool:
        """After a trial is recorded: True to run it again (a redo; both are kept).

        ``row`` is the recorded trial row with the trial's own measures
        (:meth:`study.trial.loop.TrialResult.metrics`: ``input_time_s``,
        ``mean_beta``...) under it, for a summary of the trial.
        """
        return False

    def survey(self, participant: str, survey: Survey) -> pd.DataFrame | None:
        """The participant's survey answers (None: no survey)."""
        return None


class SessionStopped(StudyError):
    """The experimenter stopped the session; what ran is recorded and resumable."""


class PhaseOrderError(StudyError):
    """A phase was asked for before the phases it requires ran for this participant."""


def wanted_phases(protocol: Protocol, phases: Sequence[str] | None) -> list[str]:
    """The names of the phases a session runs (all of the protocol's by default)."""
    return [phase.name for phase in protocol.phases] if phases is None else list(phases)


def check_phases(
    protocol: Protocol, participant: str, wanted: Sequence[str], ran: set[str]
) -> None:
    """Refuse unknown phases and a selection whose requirements neither ran nor are in it.

    Raises:
        UsageError: If a phase name is unknown.
        PhaseOrderError: If a selected phase requires one that neither ran nor is selected.
    """
    names = [phase.name for phase in protocol.phases]
    unknown = [name for name in wanted if name not in names]
    if unknown:
        raise UsageError(f"unknown phase(s) {', '.join(unknown)} (phases: {', '.join(names)})")
    for phase in protocol.phases:
        if phase.name in wanted:
            missing = [req for req in phase.requires if req not in ran and req not in wanted]
            if missing:
                raise PhaseOrderError(_order_message(phase, participant, missing))


def check_started(phase: Phase, participant: str, ran: set[str]) -> None:
    """Refuse to start ``phase`` while a phase it requires has no trial that ran.

    Raises:
        PhaseOrderError: If a required phase has no trial that ran.
    """
    missing = [req for req in phase.requires if req not in ran]
    if missing:
        raise PhaseOrderError(_order_message(phase, participant, missing))


def _order_message(phase: Phase, participant: str, missing: Sequence[str]) -> str:
    return (
        f"phase {phase.name!r} of {participant} requires {', '.join(map(repr, missing))}, "
        "in which no trial has run for this participant (all skipped or not run yet); "
        "run it first"
    )
