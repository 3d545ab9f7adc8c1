"""What a participant's session sends to the run folder, as typed records.

A session produces three kinds of record (a finished trial, a model
checkpoint, the survey) and, in a worker, a :class:`Done` at the end. A
:class:`Sink` receives them: :class:`StoreSink` writes them into the open
:class:`~study.store.RunStore` of this process; a worker's
:class:`QueueSink` encodes them as :data:`Message` values for the driver,
which decodes each with :func:`record` (the one place a message becomes files).
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import pandas as pd

from study.store import RunStore

if TYPE_CHECKING:
    from assist.base import Assistant


@dataclass(frozen=True)
class TrialRecord:
    """One finished trial (as :meth:`RunStore.record_trial` takes it).

    Attributes:
        index: The participant's index in the run.
        participant: Pseudonym.
        trial_id: The trial's id within the participant.
        seed: The seed the trial ran from.
        steps: One row per control step.
        row: The trial's row of the trials table.
    """

    index: int
    participant: str
    trial_id: str
    seed: int
    steps: pd.DataFrame
    row: dict[str, Any]


@dataclass(frozen=True)
class ModelRecord:
    """A checkpoint of training round ``round``, as the bytes of its files.

    Attributes:
        index: The participant's index in the run.
        participant: Pseudonym.
        round: The training round.
        weights: The checkpoint's bytes.
        sidecar: Its JSON sidecar's bytes, if it has one.
    """

    index: int
    participant: str
    round: int
    weights: bytes
    sidecar: bytes | None


@dataclass(frozen=True)
class SurveyRecord:
    """A participant's survey answers.

    Attributes:
        index: The participant's index in the run.
        participant: Pseudonym.
        answers: One row per item.
    """

    index: int
    participant: str
    answers: pd.DataFrame


@dataclass(frozen=True)
class Done:
    """A worker's session ended.

    Attributes:
        index: The participant's index in the run.
        error: The traceback of what it raised (None: it completed).
    """

    index: int
    error: str | None = None


Message = TrialRecord | ModelRecord | SurveyRecord | Done
"""Everything a worker sends to the driver."""


class Sink(Protocol):
    """Where a participant's session goes (a store, or the queue of a worker)."""

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        """Record one finished trial (as :meth:`RunStore.record_trial`)."""

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        """Checkpoint and commit training round ``round``."""

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        """Record the survey answers."""


class StoreSink:
    """A :class:`Sink` that writes into an open run store.

    Args:
        store: The open run store.
        on_trial: Called after each recorded trial (e.g. a progress bar).
    """

    def __init__(self, store: RunStore, on_trial: Callable[[], None] | None = None) -> None:
        self.store = store
        self.on_trial = on_trial

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        """Record one finished trial."""
        self.store.record_trial(participant, trial_id, seed, steps, row)
        if self.on_trial is not None:
            self.on_trial()

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        """Save the checkpoint where the store wants it, then commit it."""
        assistant.save(self.store.model_path(participant, round))
        self.store.commit_model(participant, round)

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        """Record the survey answers."""
        self.store.record_survey(participant, answers)


class QueueSink:
    """A :class:`Sink` that sends each record, encoded as a :data:`Message`, through ``put``.

    Args:
        index: The participant's index in the run.
        put: Sends one message to the driver.
    """

    def __init__(self, index: int, put: Callable[[Message], None]) -> None:
        self.index = index
        self.put = put

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        """Send one finished trial."""
        self.put(TrialRecord(self.index, participant, trial_id, seed, steps, dict(row)))

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        """Send a checkpoint as the bytes of its files."""
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "model.pt"
            assistant.save(path)
            sidecar = path.with_suffix(".json")
            extra = sidecar.read_bytes() if sidecar.is_file() else None
            self.put(ModelRecord(self.index, participant, round, path.read_bytes(), extra))

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        """Send the survey answers."""
        self.put(SurveyRecord(self.index, participant, answers))


def record(store: RunStore, message: Message) -> None:
    """Write one message from a worker into ``store`` (a :class:`Done` writes nothing)."""
    if isinstance(message, TrialRecord):
        store.record_trial(
            message.participant, message.trial_id, message.seed, message.steps, message.row
        )
    elif isinstance(message, ModelRecord):
        path = store.model_path(message.participant, message.round)
        path.write_bytes(message.weights)
        if message.sidecar is not None:
            path.with_suffix(".json").write_bytes(message.sidecar)
        store.commit_model(message.participant, message.round)
    elif isinstance(message, SurveyRecord):
        store.record_survey(message.participant, message.answers)
