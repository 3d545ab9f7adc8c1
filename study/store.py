"""Run folders that survive a crash: atomic files and an append-only journal (DESIGN §8).

A run folder holds::

    meta.json                         caller's meta + protocol sha256, versions, creation time
    journal.jsonl                     one line per finished trial, model checkpoint, survey
    parts/<participant>/<trial>.parquet     the trial's steps (+ participant, trial_id columns)
    parts/<participant>/<trial>.trial.json  the trial's row of the trials table
    parts/<participant>/_survey.parquet     the participant's survey answers
    models/<participant>/<round>.pt (+ .json)
    trials.parquet, steps/<participant>.parquet, survey.parquet   rebuilt by finalize()

Every file is written to a temp file beside its target, fsynced and renamed over
it (:func:`atomic_write_bytes`). A trial, checkpoint or survey counts once its
journal line is complete, and that line is appended (and fsynced) only after its
files are in place. After a ``kill -9`` at any moment, therefore, whatever the
journal lists is whole on disk (:meth:`RunStore.open` checks every sha256), and
the record in flight left at most unjournaled files, which are not counted and
are overwritten when it is recorded again. A journal line cut off by the kill is
dropped and reported in :attr:`RunStore.recovered`.

One process writes a run at a time. Opening a run only reads it; the repairs
(dropping a cut-off journal line, deleting stray temp files) wait for the first
write. Participants are named by pseudonym only (:data:`PSEUDONYM`).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import io
import itertools
import json
import os
import platform
import re
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

import numpy as np
import pandas as pd

from study.errors import StudyError

FORMAT_VERSION = 1
"""Version of the run-folder layout written by this module."""

PARQUET_COMPRESSION: Final = "zstd"

PSEUDONYM = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,31}")
"""A participant id: a letter, then up to 31 letters, digits, ``_`` or ``-``."""

TRIAL_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")
"""A trial id: a letter or digit, then up to 63 letters, digits, ``_`` or ``-``."""

META, JOURNAL = "meta.json", "journal.jsonl"
TRIALS, SURVEY = "trials.parquet", "survey.parquet"
PARTS, MODELS, STEPS = "parts", "models", "steps"

SURVEY_COLUMNS = ("scale", "item", "value", "synthetic")
"""Columns a survey table must have (the store adds ``participant`` in front)."""

_RESERVED_META = ("format_version", "created", "protocol_sha256", "versions")
_SHA256 = re.compile(r"[0-9a-f]{64}")
_TMP_SUFFIX = ".tmp"
_INT64 = (-(2**63), 2**63 - 1)
_tmp_counter = itertools.count()


class RecordingError(StudyError):
    """A run folder cannot be created, read or written (corrupt, changed, in use...)."""


# ---------------------------------------------------------------- atomic files


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Replace ``path`` with ``data`` so that a crash leaves either the old or the new file.

    The bytes go to a temp file in the same folder, which is flushed, fsynced and
    renamed over ``path``; then the folder is fsynced so the rename is durable.

    Args:
        path: Target file; its folder must exist.
        data: The whole new content.

    Raises:
        RecordingError: If any step fails; the old file is then intact and the
            temp file removed.
    """
    path = Path(path)
    tmp, fd = _create_temp(path)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise RecordingError(f"cannot write {path}: {exc}") from exc
        raise
    _fsync_dir(path.parent)


def atomic_write_parquet(path: Path, frame: pd.DataFrame) -> None:
    """Write ``frame`` as Parquet (no index, zstd) atomically; equal frames give equal bytes.

    Raises:
        RecordingError: If the frame cannot be stored as Parquet or the write fails.
    """
    atomic_write_bytes(path, _parquet_bytes(frame, str(path)))


def atomic_write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as indented JSON atomically.

    numpy scalars and arrays become plain values; NaN and infinities are written
    as Python's ``json`` writes and reads them (``NaN``, ``Infinity``).

    Raises:
        RecordingError: If ``obj`` is not JSON-able or the write fails.
    """
    atomic_write_bytes(path, _json_bytes(obj, str(path)))


def _create_temp(path: Path) -> tuple[Path, int]:
    """A new temp file beside ``path`` (open for writing, mode from the umask)."""
    while True:
        tmp = path.with_name(f".{path.name}.{os.getpid()}-{next(_tmp_counter)}{_TMP_SUFFIX}")
        try:
            return tmp, os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:  # left by a killed process that had our pid
            continue
        except OSError as exc:
            raise RecordingError(f"cannot write {path}: {exc}") from exc


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise RecordingError(f"cannot sync folder {folder}: {exc}") from exc


def _parquet_bytes(frame: pd.DataFrame, what: str) -> bytes:
    try:
        return frame.to_parquet(
            None, engine="pyarrow", index=False, compression=PARQUET_COMPRESSION
        )
    except (TypeError, ValueError, NotImplementedError) as exc:  # pyarrow's errors derive these
        raise RecordingError(f"cannot store {what} as Parquet: {exc}") from exc


def _through_parquet(frame: pd.DataFrame, what: str) -> pd.DataFrame:
    """``frame`` as it reads back from its Parquet file (e.g. None, not NaN, for a missing bool)."""
    return pd.read_parquet(io.BytesIO(_parquet_bytes(frame, what)))


def _json_default(value: object) -> object:
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON-able")


def _json_bytes(obj: Any, what: str) -> bytes:
    try:
        text = json.dumps(obj, indent=2, ensure_ascii=False, default=_json_default)
    except (TypeError, ValueError) as exc:
        raise RecordingError(f"cannot store {what} as JSON: {exc}") from exc
    return (text + "\n").encode()


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# ---------------------------------------------------------------- validation


def _check_pseudonym(participant: object) -> str:
    if not isinstance(participant, str) or not PSEUDONYM.fullmatch(participant):
        raise RecordingError(
            f"participant id {participant!r} is not a pseudonym: expected a letter, then up to "
            "31 letters, digits, '_' or '-' (e.g. P07); never a name or an e-mail"
        )
    return participant


def _check_trial_id(trial_id: object) -> str:
    if not isinstance(trial_id, str) or not TRIAL_ID.fullmatch(trial_id):
        raise RecordingError(
            f"trial id {trial_id!r} is invalid: expected a letter or digit, then up to "
            "63 letters, digits, '_' or '-'"
        )
    return trial_id


def _check_int(value: object, what: str, low: int = _INT64[0]) -> int:
    if isinstance(value, np.integer):
        value = int(value)
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= _INT64[1]:
        raise RecordingError(f"{what} must be an integer in [{low}, 2**63 - 1], got {value!r}")
    return value


def _check_sha(sha: object, what: str) -> str:
    if not isinstance(sha, str) or not _SHA256.fullmatch(sha):
        raise RecordingError(f"{what} must be a sha256 as 64 lowercase hex digits, got {sha!r}")
    return sha


def _with_ids(frame: object, ids: Mapping[str, str], what: str) -> pd.DataFrame:
    """``frame`` with a fresh index and the ``ids`` as leading string columns."""
    if not isinstance(frame, pd.DataFrame):
        raise RecordingError(f"{what} must be a pandas DataFrame, got {type(frame).__name__}")
    names = list(frame.columns)
    if any(not isinstance(name, str) for name in names) or len(set(names)) != len(names):
        raise RecordingError(f"{what} needs unique string column names, got {names}")
    out = frame.reset_index(drop=True)
    for name, value in reversed(list(ids.items())):
        if name in out.columns:
            if not (out[name] == value).all():
                raise RecordingError(f"{what} has a {name!r} column that is not all {value!r}")
            out = out.drop(columns=name)
        out.insert(0, name, pd.Series(value, index=out.index, dtype="str"))
    return out


def _scalar(key: str, value: object) -> object:
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise RecordingError(
        f"trial row {key!r} is a {type(value).__name__}; "
        "row values must be bool, int, float, str or None"
    )


def _kind(value: object) -> str | None:
    """The family a row value belongs to in a table column (None goes with any)."""
    if value is None:
        return None
    if isinstance(value, bool):
        return "bool"
    return "str" if isinstance(value, str) else "number"


# ---------------------------------------------------------------- journal


@dataclass(frozen=True)
class _Entry:
    """One journal line: what was recorded and the files that hold it.

    Attributes:
        kind: ``trial``, ``model`` or ``survey``.
        participant: The participant's pseudonym.
        name: Trial id, model round, or ``survey``.
        files: Each file as (path relative to the run folder, sha256).
        line: 1-based line number in the journal.
    """

    kind: str
    participant: str
    name: str
    files: tuple[tuple[str, str], ...]
    line: int


_LINE_FIELDS: dict[str, dict[str, type | tuple[type, ...]]] = {
    "trial": {
        "participant": str,
        "trial_id": str,
        "seed": int,
        "part": str,
        "sha256": str,
        "row_sha256": str,
        "rows": int,
    },
    "model": {
        "participant": str,
        "round": int,
        "path": str,
        "sha256": str,
        "sidecar_sha256": (str, type(None)),
    },
    "survey": {"participant": str, "part": str, "sha256": str, "rows": int},
}


def _part(participant: str, trial_id: str) -> str:
    return f"{PARTS}/{participant}/{trial_id}.parquet"


def _row_file(participant: str, trial_id: str) -> str:
    return f"{PARTS}/{participant}/{trial_id}.trial.json"


def _survey_part(participant: str) -> str:
    return f"{PARTS}/{participant}/_survey.parquet"


def _model_file(participant: str, round: int, suffix: str = ".pt") -> str:
    return f"{MODELS}/{participant}/{round}{suffix}"


def _parse_line(obj: object, line: int, where: str) -> _Entry:
    """Check one decoded journal line and name its files."""
    kind = obj.get("kind") if isinstance(obj, dict) else None
    if not isinstance(obj, dict) or kind not in _LINE_FIELDS:
        raise RecordingError(
            f"corrupt {where} line {line}: expected an object with kind "
            f"{' | '.join(sorted(_LINE_FIELDS))}, got {str(obj)[:80]!r}"
        )
    for key, types in _LINE_FIELDS[kind].items():
        value = obj.get(key)
        if not isinstance(value, types) or isinstance(value, bool):
            raise RecordingError(f"corrupt {where} line {line}: bad or missing {key!r}")
    try:
        participant = _check_pseudonym(obj["participant"])
        if kind == "trial":
            trial_id = _check_trial_id(obj["trial_id"])
            expected = _part(participant, trial_id)
            files: tuple[tuple[str, str], ...] = (
                (expected, obj["sha256"]),
                (_row_file(participant, trial_id), obj["row_sha256"]),
            )
            name = trial_id
        elif kind == "model":
            round = _check_int(obj["round"], "round", low=0)
            expected = _model_file(participant, round)
            files = ((expected, obj["sha256"]),)
            if obj["sidecar_sha256"] is not None:
                files += ((_model_file(participant, round, ".json"), obj["sidecar_sha256"]),)
            name = str(round)
        else:
            expected = _survey_part(participant)
            files = ((expected, obj["sha256"]),)
            name = "survey"
        if obj.get("part", obj.get("path")) != expected:
            raise RecordingError(f"file is not {expected!r}")
        for _, sha in files:
            _check_sha(sha, "sha256")
    except RecordingError as exc:
        raise RecordingError(f"corrupt {where} line {line}: {exc}") from exc
    return _Entry(kind, participant, name, files, line)


def _read_journal(path: Path) -> tuple[list[_Entry], int, int, list[str]]:
    """Entries, end of the last whole line, file size and what was recovered."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise RecordingError(f"missing {path}: the run's journal is gone") from None
    except OSError as exc:
        raise RecordingError(f"cannot read {path}: {exc}") from exc
    end = data.rfind(b"\n") + 1
    recovered = []
    if end < len(data):
        recovered.append(
            f"{path}: ignored a cut-off last line ({len(data) - end} bytes) "
            "left by an interrupted write; the record it began is not counted"
        )
    entries: list[_Entry] = []
    seen: dict[tuple[str, str, str], int] = {}
    for number, raw in enumerate(data[:end].split(b"\n")[:-1], start=1):
        try:
            obj = json.loads(raw.decode())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RecordingError(
                f"corrupt {path} line {number}: {exc}; only a cut-off last line is recoverable"
            ) from exc
        entry = _parse_line(obj, number, str(path))
        key = (entry.kind, entry.participant, entry.name)
        if key in seen:
            raise RecordingError(
                f"corrupt {path} line {number}: {entry.kind} {entry.name!r} of "
                f"{entry.participant!r} was already journaled on line {seen[key]}"
            )
        seen[key] = number
        entries.append(entry)
    return entries, end, len(data), recovered


def _read_meta(path: Path) -> dict[str, Any]:
    try:
        meta = json.loads(path.read_bytes().decode())
    except FileNotFoundError:
        raise RecordingError(f"missing {path}: {path.parent} does not hold a run") from None
    except OSError as exc:
        raise RecordingError(f"cannot read {path}: {exc}") from exc
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RecordingError(f"corrupt {path}: {exc}") from exc
    if not isinstance(meta, dict) or any(key not in meta for key in _RESERVED_META):
        raise RecordingError(f"corrupt {path}: expected an object with keys {_RESERVED_META}")
    version = meta["format_version"]
    if version != FORMAT_VERSION:
        raise RecordingError(
            f"{path}: format version {version!r} is not supported (this store reads "
            f"{FORMAT_VERSION})"
        )
    try:
        _check_sha(meta["protocol_sha256"], "protocol_sha256")
    except RecordingError as exc:
        raise RecordingError(f"corrupt {path}: {exc}") from exc
    return meta


def _versions() -> dict[str, str | None]:
    versions: dict[str, str | None] = {"python": platform.python_version()}
    for key, dist in (
        ("numpy", "numpy"),
        ("torch", "torch"),
        ("pybullet", "pybullet"),
        ("sari", "sari-study"),
    ):
        try:
            versions[key] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            versions[key] = None
    return versions


# ---------------------------------------------------------------- the store


class RunStore:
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
        entries: list[_Entry],
        rows: dict[tuple[str, str], dict[str, Any]],
        journal_end: int,
        journal_size: int,
        recovered: tuple[str, ...],
    ) -> None:
        self.folder = folder
        self.meta = meta
        self.recovered = recovered
        self._entries = entries
        self._rows = rows
        self._kinds: dict[str, str] = {}
        for row in rows.values():
            self._check_kinds(row)
        self._journal_end = journal_end
        self._journal_size = journal_size
        self._repaired = False

    # -- opening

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
        _check_sha(protocol_sha, "protocol_sha")
        if not isinstance(meta, Mapping) or any(not isinstance(k, str) for k in meta):
            raise RecordingError("meta must be a mapping with string keys")
        clash = [key for key in _RESERVED_META if key in meta]
        if clash:
            raise RecordingError(f"meta may not set {clash}: the store writes those keys")
        journal = folder / JOURNAL
        for existing in (folder / META, journal):
            if existing.exists() and (existing == folder / META or existing.stat().st_size):
                raise RecordingError(
                    f"{folder} already holds a run ({existing} exists); open it to resume, "
                    "or choose another folder"
                )
        if folder.exists() and not folder.is_dir():
            raise RecordingError(f"{folder} exists and is not a folder")
        full = {
            "format_version": FORMAT_VERSION,
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "protocol_sha256": protocol_sha,
            "versions": _versions(),
            **meta,
        }
        data = _json_bytes(full, "meta")
        try:
            for sub in (PARTS, MODELS, STEPS):
                (folder / sub).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RecordingError(f"cannot create the run folder {folder}: {exc}") from exc
        _fsync_dir(folder)
        atomic_write_bytes(journal, b"")
        atomic_write_bytes(folder / META, data)  # last: a run exists once meta.json does
        return cls(folder, json.loads(data), [], {}, 0, 0, ())

    @classmethod
    def open(cls, folder: Path | str, expected_sha: str | None = None) -> RunStore:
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
        meta = _read_meta(folder / META)
        recorded = meta["protocol_sha256"]
        if expected_sha is not None and expected_sha != recorded:
            raise RecordingError(
                f"protocol changed: recorded sha {recorded} != {expected_sha} "
                f"({folder / META}); start a new run for the changed protocol"
            )
        journal = folder / JOURNAL
        entries, end, size, recovered = _read_journal(journal)
        rows: dict[tuple[str, str], dict[str, Any]] = {}
        for entry in entries:
            contents = [cls._verified(folder, rel, sha, journal, entry) for rel, sha in entry.files]
            if entry.kind == "trial":
                try:
                    rows[entry.participant, entry.name] = json.loads(contents[1].decode())
                except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                    raise RecordingError(f"corrupt {folder / entry.files[1][0]}: {exc}") from exc
        recovered += cls._leftovers(folder, entries)
        return cls(folder, meta, entries, rows, end, size, tuple(recovered))

    @staticmethod
    def _verified(folder: Path, rel: str, sha: str, journal: Path, entry: _Entry) -> bytes:
        path = folder / rel
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            raise RecordingError(
                f"missing {path}, journaled on {journal} line {entry.line}"
            ) from None
        except OSError as exc:
            raise RecordingError(f"cannot read {path}: {exc}") from exc
        actual = _sha256(data)
        if actual != sha:
            raise RecordingError(
                f"corrupt {path}: sha256 {actual} != {sha} journaled on line {entry.line} "
                "(truncated or changed after it was recorded)"
            )
        return data

    @staticmethod
    def _leftovers(folder: Path, entries: list[_Entry]) -> list[str]:
        journaled = {rel for entry in entries for rel, _ in entry.files}
        found = []
        for path in sorted(folder.rglob("*")):
            if not path.is_file():
                continue
            rel = path.relative_to(folder).as_posix()
            if path.name.startswith(".") and path.name.endswith(_TMP_SUFFIX):
                found.append(
                    f"{path}: temp file of an interrupted write, deleted at the next write"
                )
            elif rel.split("/")[0] in (PARTS, MODELS) and rel not in journaled:
                found.append(f"{path}: not journaled (interrupted record), ignored")
        return found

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
        _check_pseudonym(participant)
        _check_trial_id(trial_id)
        seed = _check_int(seed, "seed")
        if (participant, trial_id) in self._rows:
            raise RecordingError(
                f"trial {trial_id!r} of {participant!r} is already recorded in "
                f"{self.folder / JOURNAL}; a trial is recorded once"
            )
        ids = {"participant": participant, "trial_id": trial_id}
        frame = _with_ids(steps, ids, f"steps of trial {trial_id!r}")
        full_row = self._trial_row(row, {**ids, "seed": seed})
        part = _parquet_bytes(frame, f"steps of trial {trial_id!r}")
        row_data = _json_bytes(full_row, f"row of trial {trial_id!r}")
        self._prepare_dir(Path(PARTS, participant))
        atomic_write_bytes(self.folder / _part(participant, trial_id), part)
        atomic_write_bytes(self.folder / _row_file(participant, trial_id), row_data)
        line = {
            "kind": "trial",
            **ids,
            "seed": seed,
            "part": _part(participant, trial_id),
            "sha256": _sha256(part),
            "row_sha256": _sha256(row_data),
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
        moves = [(partial, self.folder / _model_file(participant, round))]
        if partial.with_suffix(".json").is_file():
            target = self.folder / _model_file(participant, round, ".json")
            moves.append((partial.with_suffix(".json"), target))
        shas = []
        try:
            for source, target in moves:
                with open(source, "rb") as handle:
                    shas.append(_sha256(handle.read()))
                    os.fsync(handle.fileno())
                os.replace(source, target)
        except OSError as exc:
            raise RecordingError(f"cannot commit the checkpoint {partial}: {exc}") from exc
        _fsync_dir(partial.parent)
        line = {
            "kind": "model",
            "participant": participant,
            "round": round,
            "path": _model_file(participant, round),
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
        _check_pseudonym(participant)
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
        frame = _with_ids(answers, {"participant": participant}, "survey answers")
        data = _parquet_bytes(frame, f"survey answers of {participant!r}")
        self._prepare_dir(Path(PARTS, participant))
        atomic_write_bytes(self.folder / _survey_part(participant), data)
        line = {
            "kind": "survey",
            "participant": participant,
            "part": _survey_part(participant),
            "sha256": _sha256(data),
            "rows": len(frame),
        }
        self._journal(line)

    # -- reading and consolidating

    def trials(self) -> pd.DataFrame:
        """One row per journaled trial, by participant then journal order.

        Columns: ``participant``, ``trial_id``, ``seed``, then the row keys in the
        order they first appear. Equal to what :meth:`finalize` writes, read back.
        """
        rows = [self._rows[p, t] for p, t in self._ordered("trial")]
        if not rows:
            return _through_parquet(
                pd.DataFrame(
                    {
                        "participant": pd.Series(dtype="str"),
                        "trial_id": pd.Series(dtype="str"),
                        "seed": pd.Series(dtype="int64"),
                    }
                ),
                "the trials table",
            )
        return _through_parquet(pd.DataFrame(rows), "the trials table")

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
        return self._concat([_part(p, t) for p, t in keys], "the steps table")

    def survey(self) -> pd.DataFrame:
        """Every recorded survey answer, by participant."""
        parts = [_survey_part(p) for p, _ in self._ordered("survey")]
        if not parts:
            return pd.DataFrame(
                {
                    "participant": pd.Series(dtype="str"),
                    "scale": pd.Series(dtype="str"),
                    "item": pd.Series(dtype="str"),
                    "value": pd.Series(dtype="float64"),
                    "synthetic": pd.Series(dtype="bool"),
                }
            )
        return self._concat(parts, "the survey table")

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
        return _through_parquet(stacked, what)

    def _trial_row(self, row: object, ids: dict[str, object]) -> dict[str, object]:
        if not isinstance(row, Mapping):
            raise RecordingError(f"a trial row must be a dict, got {type(row).__name__}")
        full = dict(ids)
        for key, value in row.items():
            if not isinstance(key, str):
                raise RecordingError(f"trial row keys must be strings, got {key!r}")
            value = _scalar(key, value)
            if key in ids:
                if value != ids[key]:
                    raise RecordingError(f"trial row {key!r} is {value!r}, not {ids[key]!r}")
                continue
            full[key] = value
        kinds = dict(self._kinds)
        for key, value in full.items():
            kind = _kind(value)
            if kind is not None and kinds.setdefault(key, kind) != kind:
                raise RecordingError(
                    f"trial row {key!r} is a {kind} ({value!r}) but earlier trials "
                    f"recorded {kinds[key]} values in that column"
                )
        return full

    def _check_kinds(self, row: Mapping[str, object]) -> None:
        for key, value in row.items():
            kind = _kind(value)
            if kind is not None:
                self._kinds.setdefault(key, kind)

    def _check_new_model(self, participant: str, round: int) -> None:
        _check_pseudonym(participant)
        _check_int(round, "round", low=0)
        if (participant, round) in self.models():
            raise RecordingError(f"model round {round} of {participant!r} is already committed")

    def _partial_model(self, participant: str, round: int) -> Path:
        return self.folder / _model_file(participant, round, ".partial.pt")

    def _prepare_dir(self, rel: Path) -> None:
        """Repair once, then make sure the folder ``rel`` exists (durably)."""
        self._repair()
        folder = self.folder / rel
        if not folder.is_dir():
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise RecordingError(f"cannot create {folder}: {exc}") from exc
            _fsync_dir(folder.parent)

    def _repair(self) -> None:
        """Before the first write: delete temp files left by an interrupted write."""
        if self._repaired:
            return
        for path in self.folder.rglob(f".*{_TMP_SUFFIX}"):
            path.unlink(missing_ok=True)
        self._repaired = True

    def _journal(self, line: dict[str, object]) -> None:
        """Append ``line`` to the journal and fsync it (dropping a cut-off last line first)."""
        path = self.folder / JOURNAL
        data = (json.dumps(line, separators=(",", ":"), allow_nan=False) + "\n").encode()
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
        self._entries.append(_parse_line(json.loads(data), len(self._entries) + 1, str(path)))
