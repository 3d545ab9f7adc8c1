"""When a run finished, as the report shows it (read from ``finished.json``)."""

from __future__ import annotations

import json

from analysis.load import Run
from analysis.load.files import FINISHED


def finished_text(run: Run) -> str:
    """The report's "finished" line: the time and trial count of the run's last end.

    A run without ``finished.json`` stopped before its end (``sari resume``
    finishes it) or was made before finish times were recorded; a file that
    cannot be read is said to be so rather than failing the report.
    """
    path = run.folder / FINISHED
    if not path.exists():
        return "not recorded (the run stopped before its end, or predates finish times)"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return f"{data['finished']} ({int(data['trials'])} trials recorded then)"
    except (OSError, ValueError, KeyError, TypeError):
        return f"unreadable ({path})"
