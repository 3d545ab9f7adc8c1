"""A study of studies sized by its precision: studies added in rounds until each cell is precise.

A plan with ``precision`` (:class:`~study.studies.plan.StudiesPlan`) runs in
rounds. Before each round, :func:`analysis.power.precision.stopping` reads the
journal and decides every (point, n) cell: stopped (its intervals are within
``+-precision`` at a round end, or it reached the cap of ``plan.studies``), or
open, needing the studies up to its next round end. The round runs each study
that an open cell lacks, once, with as many participants as the largest open
``n`` it is needed for (the first ``n`` participants of a run are a run of
``n``), analysed at those ``n`` only; then the rule is checked again, until no
cell is open.

Resuming: the journal alone says where each cell stands, and a round end is
only judged on its complete prefix of studies, so a run killed at any moment
and started again (with any number of workers) counts the same studies per
cell and reaches the same table as one that was never stopped.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from contextlib import AbstractContextManager, ExitStack
from pathlib import Path
from typing import Any

from analysis.power.precision import Cell, Stop, stopping
from study.studies.backends import Dispatch, failed, journal_results
from study.studies.journal import ResultsJournal
from study.studies.plan import StudiesPlan, study_seed
from study.studies.work import RUNS, StudyJob, StudyResult, study_folder


def stops_of(plan: StudiesPlan, records: list[dict[str, Any]]) -> dict[Cell, Stop]:
    """Where each (point, n) of a plan with a precision stands, from its records."""
    if plan.precision is None:
        raise ValueError("stops_of: the plan has no precision")
    cells = [(p, n) for p in range(len(plan.points)) for n in plan.ns]
    return stopping(records, cells, precision=plan.precision, batch=plan.batch, cap=plan.studies)


def round_jobs(
    plan: StudiesPlan,
    out: Path,
    journal: ResultsJournal,
    stops: dict[Cell, Stop],
    protocols: dict[tuple[int, int], dict[str, Any]],
) -> list[StudyJob]:
    """The jobs of the next round: every study an open cell lacks up to its next round end.

    They come study by study across the points (study 0 of every point, then study 1,
    ...), so a run stopped in the middle of a round has as many studies of each point.
    """
    wanted: dict[tuple[int, int], list[int]] = {}
    for (point, n), stop in stops.items():
        if stop.reason:
            continue
        for study in range(stop.next_end):
            if (point, study, n) not in journal:
                wanted.setdefault((point, study), []).append(n)
    jobs = []
    # study-major: a round stopped part-way leaves every point with the same first studies
    for (point, study), ns in sorted(wanted.items(), key=lambda item: (item[0][1], item[0][0])):
        count = max(ns)
        if (point, count) not in protocols:
            protocols[point, count] = plan.protocol_of(point, count).model_dump(mode="json")
        jobs.append(
            StudyJob(
                protocols[point, count],
                point,
                study,
                study_seed(plan.seed, study),
                tuple(sorted(ns)),
                str(study_folder(out, point, study)),
                dict(plan.train),
            )
        )
    return jobs


def _drop_done(out: Path, jobs: list[StudyJob]) -> None:
    """Delete the run folders of studies no job needs (journaled just before a kill)."""
    pending = {Path(job.folder) for job in jobs}
    for folder in sorted((out / RUNS).glob("p*/s*")):
        if folder.is_dir() and folder not in pending:
            shutil.rmtree(folder, ignore_errors=True)


def execute_rounds(
    plan: StudiesPlan,
    out: Path,
    journal: ResultsJournal,
    backend: Callable[[], AbstractContextManager[Dispatch]],
    *,
    drop: bool = False,
    progress: bool | None = None,
    on_result: Callable[[StudyResult], None] | None = None,
) -> list[dict[str, Any]]:
    """Run rounds until no cell of ``plan`` is open; return every journaled record.

    Args:
        plan: A plan with a precision.
        out: Its results folder, opened (``journal``).
        journal: The folder's journal.
        backend: Starts the backend (only once a study has to run).
        drop: Delete each study's run folder once its records are journaled.
        progress: Show a tqdm bar over the studies run.
        on_result: Called with each finished study's result (after journaling).

    Raises:
        StudiesFailed: If a study of a round raised (after the round's others
            were journaled; no further round starts).
    """
    from tqdm import tqdm

    protocols: dict[tuple[int, int], dict[str, Any]] = {}
    bar = tqdm(desc="studies", unit="study", disable=None if progress is None else not progress)
    dispatch: Dispatch | None = None
    first = True
    with ExitStack() as stack:
        stack.callback(bar.close)
        while True:
            stops = stops_of(plan, journal.records)
            jobs = round_jobs(plan, out, journal, stops, protocols)
            if drop and first:
                _drop_done(out, jobs)
            first = False
            if not jobs:
                break
            if dispatch is None:
                dispatch = stack.enter_context(backend())
            failures = journal_results(
                dispatch(jobs), journal, out, drop=drop, bar=bar, on_result=on_result
            )
            if failures:
                raise failed(out, failures, len(jobs))
    return list(journal.records)
