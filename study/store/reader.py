"""Reading a run folder: open and verify it, list what is recorded, build its tables.

:meth:`RunReader.open` reads ``meta.json`` and the journal and checks the
sha256 of every journaled file; nothing is written. The tables
(:meth:`~RunReader.trials`, :meth:`~RunReader.steps`, :meth:`~RunReader.survey`)
come from the journaled parts only, by participant then journal order, each
equal to its Parquet file read back.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Self

import pandas as pd

from analysis.layout import JOURNAL, META, MODELS, PARTS, survey_part, trial_part
from analysis.schema import SURVEY_COLUMNS as _SURVEY_TABLE_COLUMNS
from study.store.atomic import is_temp_file
from study.store.encoding import sha256_hex, through_parquet
from study.store.errors import RecordingError
from study.store.journal import Entry, Journal, read_journal
from study.store.meta import read_meta

SURVEY_COLUMNS = tuple(c for c in _SURVEY_TABLE_COLUMNS if c != "participant")
"""Columns a survey table must have (the store adds ``participant`` in front)."""

SURVEY_DTYPES = {
    "participant": "str",
    "scale": "str",
    "item": "str",
    "value": "float64",
    "synthetic": "bool",
}
"""Column -> dtype of an empty survey table (columns from :mod:`analysis.schema`)."""


class RunReader:
    """What a run folder records, verified on opening; the read side of :class:`RunStore`.

    Make one with :meth:`open`, not the constructor.

    Attributes:
        folder: The run folder.
        meta: Content of ``meta.json``.
        recovered: What :meth:`open` found left by an interrupted run and set
            aside (a cut-off journal line, unjournaled or temp files).
        header: The journal's first line (the hashes registered when the run
            started), None for a run recorded before it existed.
    """

    def __init__(
        self,
        folder: Path,
        meta: dict[str, Any],
        journal: Journal,
        rows: dict[tuple[str, str], dict[str, Any]],
        recovered: tuple[str, ...],
    ) -> None:
        self.folder = folder
        self.meta = meta
        self.recovered = recovered
        self.header = journal.header
        self._entries = list(journal.entries)
        self._rows = rows

    @classmethod
    def open(cls, folder: Path | str, expected_sha: str | None = None) -> Self:
        """Open an existing run to read it or resume it; nothing is written here.

        Args:
            folder: The run folder.
            expected_sha: sha256 of the protocol the caller is about to run; None
                skips the check.

        Raises:
            RecordingError: If meta.json or the journal is missing or corrupt
                (a cut-off *last* journal line is dropped, see :attr:`recovered`),
                the protocol changed, or a journaled file is missing or does not
                match its sha256.
        """
        folder = Path(folder)
        meta = read_meta(folder / META)
        recorded = meta["protocol_sha256"]
        if expected_sha is not None and expected_sha != recorded:
            raise RecordingError(
                f"protocol changed: recorded sha {recorded} != {expected_sha} "
                f"({folder / META}); start a new run for the changed protocol"
            )
        path = folder / JOURNAL
        journal = read_journal(path)
        rows: dict[tuple[str, str], dict[str, Any]] = {}
        for entry in journal.entries:
            contents = [_verified(folder, rel, sha, path, entry) for rel, sha in entry.files]
            if entry.kind == "trial":
                try:
                    rows[entry.participant, entry.name] = json.loads(contents[1].decode())
                except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                    raise RecordingError(
                        f"corrupt {folder / entry.files[1][0]}: {exc}", line=entry.line
                    ) from exc
        recovered = journal.recovered + _leftovers(folder, journal.entries)
        return cls(folder, meta, journal, rows, tuple(recovered))

    # -- what is recorded

    def done(self) -> set[tuple[str, str]]:
        """(participant, trial id) of every journaled trial."""
        return {(e.participant, e.name) for e in self._entries if e.kind == "trial"}

    def models(self) -> dict[tuple[str, int], Path]:
        """The committed checkpoint of every (participant, round)."""
        return {
            (e.participant, int(e.name)): self.folder / e.files[0][0]
            for e in self._entries
            if e.kind == "model"
        }

    def surveyed(self) -> set[str]:
        """Participants whose survey is recorded."""
        return {e.participant for e in self._entries if e.kind == "survey"}

    # -- the tables

    def trials(self) -> pd.DataFrame:
        """One row per journaled trial, by participant then journal order.

        Columns: ``participant``, ``trial_id``, ``seed``, then the row keys in the
        order they first appear. Equal to what :meth:`RunStore.finalize` writes, read back.
        """
        rows = [self._rows[p, t] for p, t in self._ordered("trial")]
        if not rows:
            return through_parquet(
                pd.DataFrame(
                    {
                        "participant": pd.Series(dtype="str"),
                        "trial_id": pd.Series(dtype="str"),
                        "seed": pd.Series(dtype="int64"),
                    }
                ),
                "the trials table",
            )
        return through_parquet(pd.DataFrame(rows), "the trials table")

    def steps(self, participant: str | None = None) -> pd.DataFrame:
        """The steps of every journaled trial (of one participant), in :meth:`trials` order.

        Raises:
            RecordingError: If ``participant`` has no recorded trial.
        """
        keys = self._ordered("trial")
        if participant is not None:
            known = sorted({p for p, _ in keys})
            if participant not in known:
                raise RecordingError(
                    f"no trial of participant {participant!r} is recorded (known: "
                    f"{', '.join(known) or 'none'})"
                )
            keys = [key for key in keys if key[0] == participant]
        if not keys:
            return pd.DataFrame(
                {"participant": pd.Series(dtype="str"), "trial_id": pd.Series(dtype="str")}
            )
        return self._concat([trial_part(p, t) for p, t in keys], "the steps table")

    def survey(self) -> pd.DataFrame:
        """Every recorded survey answer, by participant."""
        parts = [survey_part(p) for p, _ in self._ordered("survey")]
        if not parts:
            return pd.DataFrame(
                {c: pd.Series(dtype=SURVEY_DTYPES[c]) for c in _SURVEY_TABLE_COLUMNS}
            )
        return self._concat(parts, "the survey table")

    def _ordered(self, kind: str) -> list[tuple[str, str]]:
        entries = [e for e in self._entries if e.kind == kind]
        return [(e.participant, e.name) for e in sorted(entries, key=lambda e: e.participant)]

    def _concat(self, parts: list[str], what: str) -> pd.DataFrame:
        """The part files stacked, equal to the stack written to a file and read back."""
        frames = []
        for rel in parts:
            try:
                frames.append(pd.read_parquet(self.folder / rel))
            except (OSError, ValueError) as exc:
                raise RecordingError(f"cannot read {self.folder / rel}: {exc}") from exc
        stacked = pd.concat(frames, ignore_index=True)
        if all(frame.dtypes.equals(frames[0].dtypes) for frame in frames):
            return stacked  # same columns and types: nothing for a round trip to change
        return through_parquet(stacked, what)


def _verified(folder: Path, rel: str, sha: str, journal: Path, entry: Entry) -> bytes:
    """The bytes of a journaled file, after checking its sha256."""
    path = folder / rel
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise RecordingError(
            f"missing {path}, journaled on {journal} line {entry.line}", line=entry.line
        ) from None
    except OSError as exc:
        raise RecordingError(f"cannot read {path}: {exc}") from exc
    actual = sha256_hex(data)
    if actual != sha:
        raise RecordingError(
            f"corrupt {path}: sha256 {actual} != {sha} journaled on line {entry.line} "
            "(truncated or changed after it was recorded)",
            line=entry.line,
        )
    return data


def _leftovers(folder: Path, entries: list[Entry]) -> list[str]:
    """Files an interrupted run left: temp files, and parts or models nobody journaled."""
    journaled = {rel for entry in entries for rel, _ in entry.files}
    found = []
    for path in sorted(folder.rglob("*")):
        if not path.is_file():
            continue
        rel = path.relative_to(folder).as_posix()
        if is_temp_file(path):
            found.append(f"{path}: temp file of an interrupted write, deleted at the next write")
        elif rel.split("/")[0] in (PARTS, MODELS) and rel not in journaled:
            found.append(f"{path}: not journaled (interrupted record), ignored")
    return found
