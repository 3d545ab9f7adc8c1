"""Running a study: simulated participants through a protocol into a run folder.

- :mod:`~study.run.runner`: :func:`run`, :func:`resume`, :func:`run_participant`.
- :mod:`~study.run.participant`: :class:`ParticipantSession`, one participant's phases.
- :mod:`~study.run.session_hooks`: :class:`SessionHooks` (start, skip, redo, stop) and phase order.
- :mod:`~study.run.learners`: the assistant of each trial and the models' training rounds.
- :mod:`~study.run.messages`: the typed records a session sends, and the sinks.
- :mod:`~study.run.executors`: the process-pool and Ray backends.
- :mod:`~study.run.stored_trials`: what a run folder already holds (resume).
- :mod:`~study.run.seeds`: every random stream from the run seed.

The names load on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from analysis.lazy import lazy_names

if TYPE_CHECKING:
    from study.run.messages import Sink
    from study.run.participant import ParticipantSession
    from study.run.runner import RunFailed, resume, run, run_participant
    from study.run.session_hooks import (
        Decision,
        PhaseOrderError,
        SessionHooks,
        SessionStopped,
        TrialInfo,
    )

_LAZY = {
    "Decision": "study.run.session_hooks",
    "ParticipantSession": "study.run.participant",
    "PhaseOrderError": "study.run.session_hooks",
    "RunFailed": "study.run.runner",
    "SessionHooks": "study.run.session_hooks",
    "SessionStopped": "study.run.session_hooks",
    "Sink": "study.run.messages",
    "TrialInfo": "study.run.session_hooks",
    "resume": "study.run.runner",
    "run": "study.run.runner",
    "run_participant": "study.run.runner",
}


__getattr__ = lazy_names(__name__, _LAZY)


__all__ = [
    "Decision",
    "ParticipantSession",
    "PhaseOrderError",
    "RunFailed",
    "SessionHooks",
    "SessionStopped",
    "Sink",
    "TrialInfo",
    "resume",
    "run",
    "run_participant",
]
