"""Running a plan's studies into one resumable results folder, here, on processes or on Ray.

The results folder holds ``plan.json`` (the :class:`~study.studies.plan.StudiesPlan`,
written once, atomically), ``journal.jsonl`` (:mod:`study.studies.journal`: one
record per analysed (point, study, n)) and ``runs/pNNN/sKKKK/``, the run folder
of each study (:mod:`study.studies.work`).

:func:`execute` opens or starts the folder: the same plan again resumes it
(a different plan is refused, naming what differs). Studies with every n
journaled are skipped; every other study runs as one job (a killed one
resumes from its run folder's own journal, so nothing it recorded is run
again), and only the records the journal lacks are appended, as each study
finishes, by this process alone: a kill at any moment loses at most the
studies in flight, and none is journaled twice. ``drop=True`` deletes a study's
run folder once its records are journaled.

The studies run on a backend of :mod:`study.studies.backends`. Every study's
recording depends only on its seed, so every backend and worker count journals
the same records (in another order); the table sorts them.

A plan with a precision runs in rounds instead (:mod:`study.studies.rounds`),
on the same backends.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from study.errors import UsageError
from study.store import atomic_write_json
from study.studies.backends import (
    BACKENDS,
    Runner,
    StudiesFailed,
    backend_of,
    failed,
    journal_results,
)
from study.studies.journal import ResultsJournal
from study.studies.plan import StudiesPlan, study_seed
from study.studies.rounds import execute_rounds
from study.studies.work import StudyJob, StudyResult, run_study, study_folder

__all__ = ["BACKENDS", "PLAN", "StudiesFailed", "execute", "open_folder", "read_folder"]

PLAN = "plan.json"
"""File name of the plan in the results folder."""


def open_folder(out: Path, plan: StudiesPlan) -> ResultsJournal:
    """Start the results folder ``out`` for ``plan``, or reopen it when it holds the same plan.

    Raises:
        UsageError: If ``out`` holds another plan (naming the keys that differ),
            or is a file.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out} exists and is not a folder")
    path = out / PLAN
    if path.is_file():
        stored = StudiesPlan.from_dict(json.loads(path.read_text()))
        differ = stored.differences(plan)
        if differ:
            raise UsageError(
                f"{out} holds another plan (it differs in: {', '.join(differ)}); resume it "
                "with the same command and options, or choose another --out"
            )
    else:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, plan.to_dict())
    return ResultsJournal(out)


def read_folder(out: Path, plan: StudiesPlan) -> ResultsJournal:
    """The journal of a results folder that already holds ``plan`` (nothing is run or started).

    Raises:
        UsageError: If ``out`` holds no plan, or another plan.
    """
    out = Path(out)
    if not (out / PLAN).is_file():
        raise UsageError(
            f"{out} holds no studies of studies (no {PLAN}); run the command without "
            "--report-only first"
        )
    return open_folder(out, plan)


def _jobs(plan: StudiesPlan, out: Path, journal: ResultsJournal) -> list[StudyJob]:
    protocols: dict[int, dict[str, Any]] = {}
    jobs = []
    for point, study in plan.units():
        missing = tuple(n for n in plan.ns if (point, study, n) not in journal)
        if not missing:
            continue
        if point not in protocols:
            protocols[point] = plan.protocol_of(point).model_dump(mode="json")
        jobs.append(
            StudyJob(
                protocols[point],
                point,
                study,
                study_seed(plan.seed, study),
                missing,
                str(study_folder(out, point, study)),
                dict(plan.train),
            )
        )
    return jobs


def execute(
    plan: StudiesPlan,
    out: str | Path,
    *,
    workers: int = 1,
    backend: str = "process",
    address: str | None = None,
    drop: bool = False,
    progress: bool | None = None,
    on_result: Callable[[StudyResult], None] | None = None,
    runner: Runner = run_study,
) -> list[dict[str, Any]]:
    """Run every study of ``plan`` that ``out`` lacks; return every journaled record.

    Args:
        plan: The plan.
        out: The results folder (made, or resumed with the same plan).
        workers: Studies at once.
        backend: ``process`` or ``ray``.
        address: Ray cluster to join (default: ``RAY_ADDRESS``, else a local one).
        drop: Delete each study's run folder once its records are journaled.
        progress: Show a tqdm bar over the studies (default: when stderr is a terminal).
        on_result: Called with each finished study's result (after journaling).
        runner: What runs one study (default :func:`~study.studies.work.run_study`;
            it must pickle for the process and Ray backends).

    Returns:
        The records of the whole plan, in journal order.

    Raises:
        UsageError: For a bad backend or worker count, or another plan in ``out``.
        StudiesFailed: If a study raised (after the others were journaled).
    """
    from tqdm import tqdm

    if backend not in BACKENDS:
        raise UsageError(f"unknown backend {backend!r} (choices: {', '.join(BACKENDS)})")
    if workers < 1:
        raise UsageError(f"workers must be >= 1, got {workers}")
    out = Path(out)
    journal = open_folder(out, plan)
    if plan.precision is not None:
        return execute_rounds(
            plan,
            out,
            journal,
            lambda: backend_of(workers, backend, address, runner),
            drop=drop,
            progress=progress,
            on_result=on_result,
        )
    jobs = _jobs(plan, out, journal)
    if drop:  # a study journaled just before a kill keeps its folder until now
        pending = {(job.point, job.study) for job in jobs}
        for point, study in plan.units():
            if (point, study) not in pending:
                shutil.rmtree(study_folder(out, point, study), ignore_errors=True)
    total = len(plan.units())
    bar = tqdm(
        total=total,
        initial=total - len(jobs),
        desc="studies",
        unit="study",
        disable=None if progress is None else not progress,
    )
    try:
        if not jobs:
            failures: list[str] = []
        else:
            with backend_of(workers, backend, address, runner) as dispatch:
                failures = journal_results(
                    dispatch(jobs), journal, out, drop=drop, bar=bar, on_result=on_result
                )
    finally:
        bar.close()
    if failures:
        raise failed(out, failures, len(jobs))
    return list(journal.records)
