"""The journal: one JSON line per finished record, appended only once its files are in place.

The first line (written when the run starts) holds the hashes of what the run
registered, ``kind`` ``run`` (:mod:`analysis.plan.identity`: ``protocol_sha256``,
``protocol_json_sha256``, ``plan_sha256``); a journal of a run recorded before
that line existed starts with a record. Every other line is a compact JSON object
(:func:`encode_line`) with a ``kind``:

- ``trial``: ``participant``, ``trial_id``, ``seed``, ``part`` (the steps
  file), ``sha256`` (of the steps), ``row_sha256`` (of the row file), ``rows``;
- ``model``: ``participant``, ``round``, ``path`` (the checkpoint),
  ``sha256``, ``sidecar_sha256`` (None without a sidecar);
- ``survey``: ``participant``, ``part``, ``sha256``, ``rows``.

File paths must be the ones :mod:`analysis.layout` gives. Reading
(:func:`read_journal`) refuses a corrupt or repeated line, except that a
cut-off *last* line, left by a write the process did not finish, is set aside
and reported: the record it began does not count.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from analysis.layout import model_file, survey_part, trial_part, trial_row_file
from analysis.plan.identity import HEADER_FIELDS, HEADER_KIND
from study.store.checks import check_int, check_participant, check_sha, check_trial_id
from study.store.errors import RecordingError


@dataclass(frozen=True)
class Entry:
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


LINE_FIELDS: dict[str, dict[str, type | tuple[type, ...]]] = {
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
"""The keys of a line of each kind, with their JSON types."""


class Journal(NamedTuple):
    """What :func:`read_journal` found.

    Attributes:
        entries: The whole lines, in order.
        end: Byte offset just after the last whole line.
        size: Size of the file [bytes] (more than ``end`` after a cut-off line).
        recovered: What was set aside (a cut-off last line), one sentence each.
        header: The first line's hashes (kind ``run``), None for a journal without one.
    """

    entries: list[Entry]
    end: int
    size: int
    recovered: list[str]
    header: dict[str, object] | None = None


def encode_line(line: dict[str, object]) -> bytes:
    """One journal line as bytes: compact JSON, no NaN, a final newline."""
    return (json.dumps(line, separators=(",", ":"), allow_nan=False) + "\n").encode()


def parse_line(obj: object, line: int, where: str) -> Entry:
    """Check one decoded journal line and name its files.

    Args:
        obj: The decoded JSON value.
        line: Its 1-based line number.
        where: The journal's path, for messages.

    Raises:
        RecordingError: If a key is missing or of the wrong type, an id or sha256
            is invalid, or a file is not where the layout puts it.
    """
    kind = obj.get("kind") if isinstance(obj, dict) else None
    if not isinstance(obj, dict) or kind not in LINE_FIELDS:
        raise RecordingError(
            f"corrupt {where} line {line}: expected an object with kind "
            f"{' | '.join(sorted(LINE_FIELDS))}, got {str(obj)[:80]!r}",
            line=line,
        )
    for key, types in LINE_FIELDS[kind].items():
        value = obj.get(key)
        if not isinstance(value, types) or isinstance(value, bool):
            raise RecordingError(f"corrupt {where} line {line}: bad or missing {key!r}", line=line)
    try:
        participant = check_participant(obj["participant"])
        if kind == "trial":
            trial_id = check_trial_id(obj["trial_id"])
            expected = trial_part(participant, trial_id)
            files: tuple[tuple[str, str], ...] = (
                (expected, obj["sha256"]),
                (trial_row_file(participant, trial_id), obj["row_sha256"]),
            )
            name = trial_id
        elif kind == "model":
            round = check_int(obj["round"], "round", low=0)
            expected = model_file(participant, round)
            files = ((expected, obj["sha256"]),)
            if obj["sidecar_sha256"] is not None:
                files += ((model_file(participant, round, ".json"), obj["sidecar_sha256"]),)
            name = str(round)
        else:
            expected = survey_part(participant)
            files = ((expected, obj["sha256"]),)
            name = "survey"
        if obj.get("part", obj.get("path")) != expected:
            raise RecordingError(f"file is not {expected!r}")
        for _, sha in files:
            check_sha(sha, "sha256")
    except RecordingError as exc:
        raise RecordingError(f"corrupt {where} line {line}: {exc}", line=line) from exc
    return Entry(kind, participant, name, files, line)


def read_journal(path: Path) -> Journal:
    """Read and check a whole journal, setting aside a cut-off last line.

    Raises:
        RecordingError: If the file is missing or unreadable, a line before the
            last is not whole JSON, a line is invalid (:func:`parse_line`), or a
            record is journaled twice.
    """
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
    entries: list[Entry] = []
    header = None
    seen: dict[tuple[str, str, str], int] = {}
    for number, raw in enumerate(data[:end].split(b"\n")[:-1], start=1):
        try:
            obj = json.loads(raw.decode())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RecordingError(
                f"corrupt {path} line {number}: {exc}; only a cut-off last line is recoverable",
                line=number,
            ) from exc
        if isinstance(obj, dict) and obj.get("kind") == HEADER_KIND:
            header = parse_header(obj, number, str(path))
            continue
        entry = parse_line(obj, number, str(path))
        key = (entry.kind, entry.participant, entry.name)
        if key in seen:
            raise RecordingError(
                f"corrupt {path} line {number}: {entry.kind} {entry.name!r} of "
                f"{entry.participant!r} was already journaled on line {seen[key]}",
                line=number,
            )
        seen[key] = number
        entries.append(entry)
    return Journal(entries, end, len(data), recovered, header)


def parse_header(obj: dict[str, object], line: int, where: str) -> dict[str, object]:
    """Check the journal's first line (the run's registered hashes).

    Raises:
        RecordingError: If it is not line 1 or a hash is missing or malformed.
    """
    if line != 1:
        raise RecordingError(
            f"corrupt {where} line {line}: the run's hashes belong on line 1 only", line=line
        )
    for key in HEADER_FIELDS:
        value = obj.get(key)
        if value is None and key == "plan_sha256":
            continue
        try:
            check_sha(value, key)
        except RecordingError as exc:
            raise RecordingError(f"corrupt {where} line {line}: {exc}", line=line) from exc
    return obj
