"""The store's error: a run folder that cannot be created, read or written."""

from __future__ import annotations

from study.errors import StudyError


class RecordingError(StudyError):
    """A run folder cannot be created, read or written (corrupt, changed, in use...)."""
