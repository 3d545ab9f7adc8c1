"""``finished.json``: when a run (or a participant's session) last came to its end.

``meta.json`` is written once, when the run folder is made, and says when the run
was created; this file says when it last finished: the UTC time (seconds) and
the number of trials the journal holds then. ``sari run`` and ``sari resume``
write it after the tables are rebuilt with every participant done, ``sari
session`` after a participant's complete session. A stopped run has none (or
the one of an earlier end), which the report says. The recordings never depend
on it, so runs stay identical whether or not it is there.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

from analysis.load.files import FINISHED
from study.store import atomic_write_json


def mark_finished(folder: str | Path, trials: int) -> Path:
    """Write ``folder/finished.json`` with the current UTC time.

    Args:
        folder: The run folder.
        trials: Trials recorded in the run at its end.

    Returns:
        The file's path.
    """
    path = Path(folder) / FINISHED
    now = datetime.now(UTC).isoformat(timespec="seconds")
    atomic_write_json(path, {"finished": now, "trials": int(trials)})
    return path
