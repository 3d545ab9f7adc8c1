"""Studies of studies: many whole simulated studies, for power curves and assumption sweeps.

- :mod:`~study.studies.plan`: :class:`StudiesPlan` (protocol, grid points, participant
  numbers, studies, seeds; the nested design) and :func:`new_plan`.
- :mod:`~study.studies.grid`: ``--vary KEY=V1,V2`` into grid points (:func:`expand_grid`).
- :mod:`~study.studies.work`: one study run (or resumed) and analysed at each n
  (:func:`run_study`).
- :mod:`~study.studies.journal`: the results journal, one fsynced line per (study, n).
- :mod:`~study.studies.backends`: where the studies run (here, processes, Ray).
- :mod:`~study.studies.execute`: the resumable results folder (:func:`execute`).
- :mod:`~study.studies.rounds`: a plan sized by its precision, run in rounds.
- :mod:`~study.studies.results`: the verdict table, smallest n, figure and text
  (:func:`summarize`).

Used by ``sari power --simulate`` and ``sari sweep`` (:mod:`study.commands.studies`).
"""

from __future__ import annotations

from study.studies.execute import (
    BACKENDS,
    PLAN,
    StudiesFailed,
    execute,
    open_folder,
    read_folder,
)
from study.studies.grid import expand_grid, full_key, parse_vary, split_values
from study.studies.journal import JOURNAL, JournalError, ResultsJournal
from study.studies.plan import KINDS, STUDY_TAG, StudiesPlan, new_plan, study_seed
from study.studies.results import NESTING_NOTE, TARGET, Summary, render_text, summarize
from study.studies.work import RUNS, StudyJob, StudyResult, analyse, run_study, study_folder

__all__ = [
    "BACKENDS",
    "JOURNAL",
    "KINDS",
    "NESTING_NOTE",
    "PLAN",
    "RUNS",
    "STUDY_TAG",
    "TARGET",
    "JournalError",
    "ResultsJournal",
    "StudiesFailed",
    "StudiesPlan",
    "StudyJob",
    "StudyResult",
    "Summary",
    "analyse",
    "execute",
    "expand_grid",
    "full_key",
    "new_plan",
    "open_folder",
    "parse_vary",
    "read_folder",
    "render_text",
    "run_study",
    "split_values",
    "study_folder",
    "study_seed",
    "summarize",
]
