"""Read a run folder written by ``sari run`` into tables for analysis (DESIGN §8).

A run folder holds ``meta.json``, ``trials.parquet``, ``steps/<participant>.parquet``
and, once the survey ran, ``survey.parquet``. :func:`load` reads the metadata,
the trials and the survey, and computes every trial's metrics from the step
columns they need; the whole step tables (about a million rows for the paper's
ten participants) are read on first use of :attr:`Run.steps`.

A recording holds what was measured; the metrics (``effort``, ``input_time_s``,
``reference_time_s``...) are computed on read by :mod:`analysis.metrics`, with
effort against the reference of the whole run: the participant's mean
successful No-Assist completion time of the task over all their No-Assist
trials. Metrics an older run folder stored are ignored and recomputed.

Real sessions may hold skipped trials (``outcome == "skipped"``, no steps) and
redone ones (``attempt`` 0, 1... of the same ``trial`` of a phase). Only the
last attempt of each trial that ran *counts*: :attr:`Run.trials` holds those
rows and :attr:`Run.all_trials` every recorded row with an ``included`` flag.
The No-Assist reference is computed over the trials that count.

- :mod:`~analysis.load.files`: file names, the errors that name a file, readers.
- :mod:`~analysis.load.metrics_on_read`: the trials table with its metrics.
- :mod:`~analysis.load.run`: :class:`Run`.
- :mod:`~analysis.load.loader`: :func:`load` and :func:`load_experiment`.

Example::

    from analysis.load import load

    run = load("runs/paper")
    run.trials.groupby(["phase", "condition"])["effort"].mean()
    run.steps_of("S01", columns=["trial_id", "t", "beta"])
"""

from __future__ import annotations

from analysis.load.files import (
    META,
    STEPS,
    SURVEY,
    TRIALS,
    CorruptFileError,
    MissingFileError,
    RunFolderError,
)
from analysis.load.loader import load, load_experiment
from analysis.load.metrics_on_read import NEEDED_COLUMNS
from analysis.load.run import Run
from analysis.schema import BASELINE, SURVEY_COLUMNS

__all__ = [
    "BASELINE",
    "META",
    "NEEDED_COLUMNS",
    "STEPS",
    "SURVEY",
    "SURVEY_COLUMNS",
    "TRIALS",
    "CorruptFileError",
    "MissingFileError",
    "Run",
    "RunFolderError",
    "load",
    "load_experiment",
]
