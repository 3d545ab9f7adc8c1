"""The one integrity check of a run folder, shared by every command that reads one.

``sari resume``, ``report``, ``export``, ``calibrate`` and ``power`` all start with
:func:`check_run`: it opens the folder with :class:`~study.store.reader.RunReader`
(``meta.json``, every journal line, the sha256 of every journaled file) and compares
the hashes journaled when the run started with ``meta.json``
(:func:`analysis.plan.identity.hash_deviations`). A damaged folder raises
:class:`IntegrityError`, whose message ends with what to do next; a folder that is
whole but whose ``meta.json`` differs from what was registered is readable, and its
deviations are returned for the command to state (the report puts them at its top).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from analysis.layout import JOURNAL
from analysis.plan.identity import hash_deviations
from study.store.errors import RecordingError
from study.store.reader import RunReader


class IntegrityError(RecordingError):
    """A run folder that is damaged; the message names the problem and the next step."""


@dataclass(frozen=True)
class Integrity:
    """A run folder that passed the check.

    Attributes:
        reader: The opened run.
        deviations: How ``meta.json`` differs from what the journal registered, one
            sentence each (empty: nothing differs).
    """

    reader: RunReader
    deviations: tuple[str, ...]


def next_step(folder: Path, err: RecordingError) -> str:
    """What to do about ``err`` in ``folder``, as one sentence."""
    text = str(err)
    journal = folder / JOURNAL
    if "missing" in text and "meta.json" in text:
        return f"next: {folder} is not a run folder (no meta.json); check the path"
    if err.line is not None:
        return (
            f"next: restore the file from a backup, or delete line {err.line} of {journal} "
            f"(the record it names is then not counted) and run `sari resume {folder}` to "
            "record it again"
        )
    if "journal" in text:
        return f"next: restore {journal} from a backup; without it the run cannot be read"
    return f"next: restore {folder / 'meta.json'} from a backup, or record the run again"


def check_run(folder: Path | str, expected_sha: str | None = None) -> Integrity:
    """Check a run folder the way every reading command does.

    Args:
        folder: The run folder.
        expected_sha: The protocol sha256 a resume is about to run (None: no check).

    Raises:
        IntegrityError: If ``meta.json`` or the journal is missing or corrupt, or a
            journaled file is missing or does not match its sha256; the message ends
            with the next step.
    """
    folder = Path(folder)
    try:
        reader = RunReader.open(folder, expected_sha)
    except IntegrityError:
        raise
    except RecordingError as err:
        raise IntegrityError(f"{err}; {next_step(folder, err)}", line=err.line) from err
    return Integrity(reader, tuple(hash_deviations(reader.meta, reader.header)))


def checked(folder: Path | str, command: str) -> Integrity:
    """:func:`check_run` for a reading command, each deviation printed to stderr.

    Args:
        folder: The run folder.
        command: The command's name, for the message (``"export"``...).

    Raises:
        IntegrityError: As :func:`check_run`.
    """
    import sys

    result = check_run(folder)
    for line in result.deviations:
        print(f"sari {command}: DEVIATION: {line}", file=sys.stderr)
    return result


def check_resumable(folder: Path | str) -> Integrity:
    """:func:`check_run` for ``sari resume``: a run whose registered hashes differ is refused.

    A resumed run records more trials under the protocol in ``meta.json``; if that is
    not the protocol registered when the run started, resuming would mix two studies.

    Raises:
        IntegrityError: If the folder is damaged or its ``meta.json`` differs from the
            journaled hashes (a run without them, recorded before they existed, resumes).
    """
    result = check_run(folder)
    if result.reader.header is not None and result.deviations:
        raise IntegrityError(
            f"{folder}: meta.json is not what the run registered when it started: "
            f"{'; '.join(result.deviations)}; next: restore meta.json from a backup, or "
            "start a new run"
        )
    return result
