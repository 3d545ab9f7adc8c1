"""The store's error: a run folder that cannot be created, read or written."""

from __future__ import annotations

from study.errors import StudyError


class RecordingError(StudyError):
    """A run folder cannot be created, read or written (corrupt, changed, in use...).

    Attributes:
        line: The journal line the problem is on or that names the file (1-based), if any.
    """

    def __init__(self, message: str, *, line: int | None = None) -> None:
        super().__init__(message)
        self.line = line
