"""Where a run folder keeps what: the one definition of its file names and paths.

The recorder (``study.store``) writes these files and ``analysis.load`` reads
them; both take the names from here. Paths are relative to the run folder, with
``/`` separators (as the journal writes them)::

    meta.json                               caller's meta + protocol sha256, versions, creation time
    journal.jsonl                           one line per finished trial, model checkpoint, survey
    parts/<participant>/<trial>.parquet     the trial's steps (+ participant, trial_id columns)
    parts/<participant>/<trial>.trial.json  the trial's row of the trials table
    parts/<participant>/_survey.parquet     the participant's survey answers
    models/<participant>/<round>.pt (+ .json)
    trials.parquet, steps/<participant>.parquet, survey.parquet   rebuilt by finalize()
    finished.json                           when the run last finished, written by the runner

Standard library only, so any package may import it.
"""

from __future__ import annotations

META, JOURNAL = "meta.json", "journal.jsonl"
TRIALS, SURVEY = "trials.parquet", "survey.parquet"
PARTS, MODELS, STEPS = "parts", "models", "steps"

FINISHED = "finished.json"
"""When the run last finished (``{"finished": ISO time, "trials": n}``), written by the
runner once every participant ran (absent in runs that stopped, or made before it existed)."""


def trial_part(participant: str, trial_id: str) -> str:
    """The steps file of a trial."""
    return f"{PARTS}/{participant}/{trial_id}.parquet"


def trial_row_file(participant: str, trial_id: str) -> str:
    """The file of a trial's row of the trials table."""
    return f"{PARTS}/{participant}/{trial_id}.trial.json"


def survey_part(participant: str) -> str:
    """The file of a participant's survey answers."""
    return f"{PARTS}/{participant}/_survey.parquet"


def model_file(participant: str, round: int, suffix: str = ".pt") -> str:
    """A checkpoint file of a model round (``.json``: its sidecar)."""
    return f"{MODELS}/{participant}/{round}{suffix}"
