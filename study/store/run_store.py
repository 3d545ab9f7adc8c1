"""Run folders that survive a crash: the store that records a run (DESIGN §8).

The folder's layout is in :mod:`analysis.layout`. Every file is written
atomically (:mod:`study.store.atomic`). A trial, checkpoint or survey counts
once its journal line (:mod:`study.store.journal`) is complete, and that line
is appended (and fsynced) only after its files are in place. After a ``kill -9``
at any moment, therefore, whatever the journal lists is whole on disk
(:meth:`RunStore.open` checks every sha256), and the record in flight left at
most unjournaled files, which are not counted and are overwritten when it is
recorded again. A journal line cut off by the kill is dropped and reported in
:attr:`RunStore.recovered`.

One process writes a run at a time. Opening a run only reads it; the repairs
(dropping a cut-off journal line, deleting stray temp files) wait for the first
write. Participants are filed under their pseudonym only (:mod:`study.ids`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from analysis.layout import (
    JOURNAL,
    META,
    MODELS,
    PARTS,
    STEPS,
    SURVEY,
    TRIALS,
    model_file,
    survey_part,
    trial_part,
    trial_row_file,
)
from analysis.plan.identity import header_line
from study.store.atomic import TMP_SUFFIX, atomic_write_bytes, atomic_write_parquet, fsync_dir
from study.store.checks import (
    check_int,
    check_participant,
    check_sha,
    check_trial_id,
    scalar,
    value_kind,
    with_ids,
)
from study.store.encoding import json_bytes, parquet_bytes, sha256_hex
from study.store.errors import RecordingError
from study.store.journal import Journal, encode_line, parse_line
from study.store.meta import check_meta, new_meta
from study.store.reader import SURVEY_COLUMNS, RunReader


class RunStore(RunReader):
    """One run folder: record trials, checkpoints and surveys; resume; consolidate.

    Make one with :meth:`create` or :meth:`open`, not the constructor.

    Attributes:
        folder: The run folder.
        meta: Content of ``meta.json``.
        recovered: What :meth:`open` found left by an interrupted run and set
            aside (a cut-off journal line, unjournaled or temp files).
    """

    def __init__(
        self,
        folder: Path,
        meta: dict[str, Any],
        journal: Journal,
        rows: dict[tuple[str, str], dict[str, Any]],
        recovered: tuple[str, ...],
    ) -> None:
        super().__init__(folder, meta, journal, rows, recovered)
        self._kinds: dict[str, str] = {}
        for row in rows.values():
            self._check_kinds(row)
        self._journal_end = journal.end
        self._journal_size = journal.size
        self._repaired = False

    @classmethod
    def create(cls, folder: Path | str, meta: Mapping[str, Any], protocol_sha: str) -> RunStore:
        """Start a new run in ``folder`` (made if missing).

        Args:
            folder: Where the run goes; it may exist but must not hold a run.
            meta: JSON-able description of the run, typically ``{"protocol":
                resolved protocol, "seed": run seed}``; stored as given, next to
                the keys the store adds (format_version, created, protocol_sha256,
                versions of python, numpy, torch, pybullet and sari).
            protocol_sha: sha256 of the resolved protocol (64 hex digits).

        Raises:
            RecordingError: If the folder already holds a run, ``meta`` uses a
                key the store writes, or a file cannot be written.
        """
        folder = Path(folder)
        check_sha(protocol_sha, "protocol_sha")
        check_meta(meta)
        journal = folder / JOURNAL
        for existing in (folder / META, journal):
            if existing.exists() and (existing == folder / META or _holds_records(existing)):
                raise RecordingError(
                    f"{folder} already holds a run ({existing} exists); open it to resume, "
                    "or choose another folder"
                )
        if folder.exists() and not folder.is_dir():
            raise RecordingError(f"{folder} exists and is not a folder")
        data = json_bytes(new_meta(meta, protocol_sha), "meta")
        try:
            for sub in (PARTS, MODELS, STEPS):
                (folder / sub).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RecordingError(f"cannot create the run folder {folder}: {exc}") from exc
        fsync_dir(folder)
        content = json.loads(data)
        # the journal's first line: what the run registered, hashed before any trial ran
        header = header_line(content, protocol_sha)
        first = encode_line(header)
        atomic_write_bytes(journal, first)
        atomic_write_bytes(folder / META, data)  # last: a run exists once meta.json does
        return cls(folder, content, Journal([], len(first), len(first), [], header), {}, ())

    # -- recording

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        """Record one finished trial: its steps and its row, then its journal line.

        Args:
            participant: Pseudonym.
            trial_id: Unique within the participant; names the part files.
            seed: Seed the trial ran from (kept in the journal and the row).
            steps: One row per control step (e.g. :meth:`TrialResult.step_frame`);
                ``participant`` and ``trial_id`` columns are put in front.
            row: The trial's row of the trials table, scalar values only;
                ``participant``, ``trial_id`` and ``seed`` are put in front.

        Raises:
            RecordingError: If the trial is already journaled, an id or value is
                invalid, a row value's type clashes with earlier rows of the same
                column (bool, number or str), or a write fails.
        """
        check_participant(participant)
        check_trial_id(trial_id)
        seed = check_int(seed, "seed")
        if (participant, trial_id) in self._rows:
            raise RecordingError(
                f"trial {trial_id!r} of {participant!r} is already recorded in "
                f"{self.folder / JOURNAL}; a trial is recorded once"
            )
        ids = {"participant": participant, "trial_id": trial_id}
        frame = with_ids(steps, ids, f"steps of trial {trial_id!r}")
        full_row = self._trial_row(row, {**ids, "seed": seed})
        part = parquet_bytes(frame, f"steps of trial {trial_id!r}")
        row_data = json_bytes(full_row, f"row of trial {trial_id!r}")
        self._prepare_dir(Path(PARTS, participant))
        atomic_write_bytes(self.folder / trial_part(participant, trial_id), part)
        atomic_write_bytes(self.folder / trial_row_file(participant, trial_id), row_data)
        line = {
            "kind": "trial",
            **ids,
            "seed": seed,
            "part": trial_part(participant, trial_id),
            "sha256": sha256_hex(part),
            "row_sha256": sha256_hex(row_data),
            "rows": len(frame),
        }
        self._journal(line)
        self._rows[participant, trial_id] = json.loads(row_data.decode())
        self._check_kinds(full_row)

    def model_path(self, participant: str, round: int) -> Path:
        """Where to save the checkpoint of ``round``; then call :meth:`commit_model`.

        A sidecar saved at ``path.with_suffix(".json")`` is committed with it.
        Files left there by an earlier, uncommitted attempt are deleted.

        Raises:
            RecordingError: If the id is invalid or that round is already committed.
        """
        self._check_new_model(participant, round)
        self._prepare_dir(Path(MODELS, participant))
        partial = self._partial_model(participant, round)
        for stale in (partial, partial.with_suffix(".json")):
            stale.unlink(missing_ok=True)
        return partial

    def commit_model(self, participant: str, round: int) -> None:
        """Move the checkpoint saved at :meth:`model_path` into place and journal it.

        Raises:
            RecordingError: If nothing was saved there, the round is already
                committed, or a file operation fails.
        """
        self._check_new_model(participant, round)
        partial = self._partial_model(participant, round)
        if not partial.is_file():
            raise RecordingError(
                f"no checkpoint at {partial}: save the model to "
                f"model_path({participant!r}, {round}) before committing it"
            )
        moves = [(partial, self.folder / model_file(participant, round))]
        if partial.with_suffix(".json").is_file():
            target = self.folder / model_file(participant, round, ".json")
            moves.append((partial.with_suffix(".json"), target))
        shas = []
        try:
            for source, target in moves:
                with open(source, "rb") as handle:
                    shas.append(sha256_hex(handle.read()))
                    os.fsync(handle.fileno())
                os.replace(source, target)
        except OSError as exc:
            raise RecordingError(f"cannot commit the checkpoint {partial}: {exc}") from exc
        fsync_dir(partial.parent)
        line = {
            "kind": "model",
            "participant": participant,
            "round": round,
            "path": model_file(participant, round),
            "sha256": shas[0],
            "sidecar_sha256": shas[1] if len(shas) > 1 else None,
        }
        self._journal(line)

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        """Record a participant's survey answers (columns :data:`SURVEY_COLUMNS`, more allowed).

        Raises:
            RecordingError: If the survey is already recorded, a column is
                missing, or a write fails.
        """
        check_participant(participant)
        if participant in self.surveyed():
            raise RecordingError(f"the survey of {participant!r} is already recorded")
        if not isinstance(answers, pd.DataFrame):
            raise RecordingError(f"survey answers must be a DataFrame, got {type(answers)}")
        missing = [c for c in SURVEY_COLUMNS if c not in answers.columns]
        if missing:
            raise RecordingError(
                f"survey answers of {participant!r} lack columns {missing} "
                f"(needed: {list(SURVEY_COLUMNS)})"
            )
        frame = with_ids(answers, {"participant": participant}, "survey answers")
        data = parquet_bytes(frame, f"survey answers of {participant!r}")
        self._prepare_dir(Path(PARTS, participant))
        atomic_write_bytes(self.folder / survey_part(participant), data)
        line = {
            "kind": "survey",
            "participant": participant,
            "part": survey_part(participant),
            "sha256": sha256_hex(data),
            "rows": len(frame),
        }
        self._journal(line)

    def finalize(self) -> None:
        """Rebuild trials.parquet, steps/<participant>.parquet and survey.parquet atomically.

        The tables come from the journaled parts only, in a fixed order
        (participant, then journal order), so equal recordings give equal files.
        """
        self._prepare_dir(Path(STEPS))
        atomic_write_parquet(self.folder / TRIALS, self.trials())
        for participant in sorted({p for p, _ in self._ordered("trial")}):
            atomic_write_parquet(
                self.folder / STEPS / f"{participant}.parquet", self.steps(participant)
            )
        atomic_write_parquet(self.folder / SURVEY, self.survey())

    # -- internals

    def _trial_row(self, row: object, ids: dict[str, object]) -> dict[str, object]:
        if not isinstance(row, Mapping):
            raise RecordingError(f"a trial row must be a dict, got {type(row).__name__}")
        full = dict(ids)
        for key, value in row.items():
            if not isinstance(key, str):
                raise RecordingError(f"trial row keys must be strings, got {key!r}")
            value = scalar(key, value)
            if key in ids:
                if value != ids[key]:
                    raise RecordingError(f"trial row {key!r} is {value!r}, not {ids[key]!r}")
                continue
            full[key] = value
        kinds = dict(self._kinds)
        for key, value in full.items():
            kind = value_kind(value)
            if kind is not None and kinds.setdefault(key, kind) != kind:
                raise RecordingError(
                    f"trial row {key!r} is a {kind} ({value!r}) but earlier trials "
                    f"recorded {kinds[key]} values in that column"
                )
        return full

    def _check_kinds(self, row: Mapping[str, object]) -> None:
        for key, value in row.items():
            kind = value_kind(value)
            if kind is not None:
                self._kinds.setdefault(key, kind)

    def _check_new_model(self, participant: str, round: int) -> None:
        check_participant(participant)
        check_int(round, "round", low=0)
        if (participant, round) in self.models():
            raise RecordingError(f"model round {round} of {participant!r} is already committed")

    def _partial_model(self, participant: str, round: int) -> Path:
        return self.folder / model_file(participant, round, ".partial.pt")

    def _prepare_dir(self, rel: Path) -> None:
        """Repair once, then make sure the folder ``rel`` exists (durably)."""
        self._repair()
        folder = self.folder / rel
        if not folder.is_dir():
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise RecordingError(f"cannot create {folder}: {exc}") from exc
            fsync_dir(folder.parent)

    def _repair(self) -> None:
        """Before the first write: delete temp files left by an interrupted write."""
        if self._repaired:
            return
        for path in self.folder.rglob(f".*{TMP_SUFFIX}"):
            path.unlink(missing_ok=True)
        self._repaired = True

    def _journal(self, line: dict[str, object]) -> None:
        """Append ``line`` to the journal and fsync it (dropping a cut-off last line first)."""
        path = self.folder / JOURNAL
        data = encode_line(line)
        try:
            with open(path, "r+b") as handle:
                size = handle.seek(0, os.SEEK_END)
                if size != self._journal_size:
                    raise RecordingError(
                        f"{path} changed since this store read it ({self._journal_size} -> "
                        f"{size} bytes): is another process writing this run?"
                    )
                if size > self._journal_end:
                    handle.truncate(self._journal_end)
                handle.seek(self._journal_end)
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as exc:
            self._journal_size = path.stat().st_size if path.exists() else 0
            raise RecordingError(f"cannot append to {path}: {exc}") from exc
        self._journal_end += len(data)
        self._journal_size = self._journal_end
        self._entries.append(parse_line(json.loads(data), len(self._entries) + 1, str(path)))


def _holds_records(journal: Path) -> bool:
    """Whether a journal holds more than the first line of a run that never wrote meta.json."""
    data = journal.read_bytes()
    if not data:
        return False
    lines = data.split(b"\n")
    if len(lines) == 2 and not lines[1]:
        try:
            return json.loads(lines[0].decode()).get("kind") != "run"
        except (UnicodeDecodeError, json.JSONDecodeError, AttributeError):
            return True
    return True
