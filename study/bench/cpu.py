"""Where a study's CPU time goes: training, simulation, recording, per participant.

:class:`CpuLedger` wraps the few calls a participant's session spends its time
in (a model's fit, a trial's control loop, writing a trial or a checkpoint) for
as long as it is entered, and adds their process CPU time
(:func:`time.process_time`) to the participant whose session is running. It
only observes: the wrapped calls run unchanged, so a run under the ledger
records the same trials as one without. It measures runs in this process
(``workers=1``), where the split is exact.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

PARTS = ("training", "simulation", "recording")
"""The parts of a participant's CPU time; the rest (set-up, bookkeeping) is ``other``.

``physics`` (the arm's ``apply``: motor command, PyBullet steps, state read-back)
is counted too, as the part of ``simulation`` that is not the control step.
"""


@dataclass
class CpuLedger:
    """CPU seconds of each participant's session, by part.

    Attributes:
        seconds: Participant index -> part (``total`` and :data:`PARTS`) -> CPU seconds.
    """

    seconds: dict[int, dict[str, float]] = field(default_factory=dict)
    _current: int | None = None

    def add(self, part: str, value: float) -> None:
        """Add ``value`` CPU seconds to ``part`` of the running participant."""
        if self._current is None:
            return
        row = self.seconds.setdefault(
            self._current, dict.fromkeys(("total", *PARTS, "physics"), 0.0)
        )
        row[part] += value

    def per_participant(self) -> list[dict[str, float]]:
        """One row per participant: total, each part and ``other``, rounded to 0.01 s."""
        out = []
        for index in sorted(self.seconds):
            row = dict(self.seconds[index])
            row["other"] = row["total"] - sum(row[p] for p in PARTS)
            out.append({"participant": index, **{k: round(v, 2) for k, v in row.items()}})
        return out

    @contextmanager
    def active(self) -> Iterator[CpuLedger]:
        """Wrap the session's calls while the block runs, restore them after."""
        from robot.panda import Panda
        from study.run import learners, messages, participant
        from study.trial import loop

        patches: list[tuple[Any, str, Any]] = [
            (learners.Model, "fit", self._timed(learners.Model.fit, "training")),
            (participant, "run_trial", self._timed(participant.run_trial, "simulation")),
            (Panda, "apply", self._timed(Panda.apply, "physics")),
            (loop.TrialResult, "step_frame", self._timed(loop.TrialResult.step_frame, "recording")),
            (
                messages.StoreSink,
                "record_trial",
                self._timed(messages.StoreSink.record_trial, "recording"),
            ),
            (
                messages.StoreSink,
                "save_model",
                self._timed(messages.StoreSink.save_model, "recording"),
            ),
            (
                participant.ParticipantSession,
                "run",
                self._session(participant.ParticipantSession.run),
            ),
        ]
        saved = [(owner, name, vars(owner)[name]) for owner, name, _ in patches]
        try:
            for owner, name, wrapped in patches:
                setattr(owner, name, wrapped)
            yield self
        finally:
            for owner, name, original in saved:
                setattr(owner, name, original)

    def _timed(self, fn: Callable[..., Any], part: str) -> Callable[..., Any]:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            t0 = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                self.add(part, time.process_time() - t0)

        return wrapped

    def _session(self, fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapped(session: Any) -> Any:
            self._current = int(session.index)
            t0 = time.process_time()
            try:
                return fn(session)
            finally:
                self.add("total", time.process_time() - t0)
                self._current = None

        return wrapped
