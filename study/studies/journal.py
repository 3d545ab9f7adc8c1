"""The results journal of a study of studies: one fsynced JSON line per analysed (study, n).

A line is a record of :mod:`analysis.power.simulated`: ``point``, ``study``,
``n``, ``seed`` and ``verdicts`` (hypothesis -> verdict), plus ``reasons``
(hypothesis -> why it was not evaluable, where it was not). Lines are only
appended, each flushed and fsynced before the next, by one writer (the driver).
A line cut off by a kill (the last one, without its newline) is set aside on
reading and overwritten by the next append; any other bad line, or a (point,
study, n) journaled twice, is an error naming the line.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from study.errors import StudyError

JOURNAL = "journal.jsonl"
"""File name of the journal in the results folder."""

_FIELDS = {"point": int, "study": int, "n": int, "seed": int, "verdicts": dict}


class JournalError(StudyError):
    """A results journal that cannot be read or appended to."""


Key = tuple[int, int, int]
"""(point, study, n) of a record."""


def key_of(record: dict[str, Any]) -> Key:
    """The (point, study, n) of a record."""
    return int(record["point"]), int(record["study"]), int(record["n"])


class ResultsJournal:
    """The journal in ``folder`` (created empty if missing), read on opening.

    Attributes:
        path: The journal file.
        records: Every whole record, in the order journaled.
        recovered: A sentence about a cut-off last line set aside, or "".
    """

    def __init__(self, folder: Path) -> None:
        self.path = Path(folder) / JOURNAL
        if not self.path.exists():
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.touch()
        data = self.path.read_bytes()
        self._end = data.rfind(b"\n") + 1
        self.recovered = (
            f"{self.path}: set aside a cut-off last line ({len(data) - self._end} bytes)"
            if self._end < len(data)
            else ""
        )
        self.records: list[dict[str, Any]] = []
        self._keys: dict[Key, int] = {}
        for number, raw in enumerate(data[: self._end].split(b"\n")[:-1], start=1):
            record = self._parse(raw, number)
            key = key_of(record)
            if key in self._keys:
                raise JournalError(
                    f"{self.path} line {number}: study {key[1]} of point {key[0]} at "
                    f"n = {key[2]} was already journaled on line {self._keys[key]}"
                )
            self._keys[key] = number
            self.records.append(record)

    def _parse(self, raw: bytes, number: int) -> dict[str, Any]:
        try:
            record = json.loads(raw.decode())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise JournalError(
                f"{self.path} line {number}: not JSON ({exc}); only a cut-off last line "
                "is recoverable"
            ) from None
        if not isinstance(record, dict):
            raise JournalError(f"{self.path} line {number}: expected a JSON object")
        for name, kind in _FIELDS.items():
            value = record.get(name)
            if not isinstance(value, kind) or isinstance(value, bool):
                raise JournalError(f"{self.path} line {number}: bad or missing {name!r}")
        return record

    def __contains__(self, key: object) -> bool:
        """Whether (point, study, n) is journaled."""
        return key in self._keys

    def append(self, record: dict[str, Any]) -> None:
        """Append ``record`` as one line, flushed and fsynced.

        Raises:
            JournalError: If its (point, study, n) is journaled already, or the
                write fails.
        """
        key = key_of(record)
        if key in self._keys:
            raise JournalError(
                f"study {key[1]} of point {key[0]} at n = {key[2]} is journaled already"
            )
        line = (json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n").encode()
        try:
            with open(self.path, "r+b") as handle:
                handle.truncate(self._end)  # drops a cut-off last line
                handle.seek(self._end)
                handle.write(line)
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as exc:
            raise JournalError(f"cannot append to {self.path}: {exc}") from exc
        self._end += len(line)
        self._keys[key] = len(self.records) + 1
        self.records.append(record)
