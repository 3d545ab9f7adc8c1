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

Backends: ``process`` with one worker runs the studies here, one after the
other; with more, on a pool of spawned processes; ``ray`` runs each study as a
Ray task (one CPU, torch on one thread) on a local instance or the cluster at
``address`` (whose nodes must see the results folder: a shared file system).
Every study's recording depends only on its seed, so every backend and worker
count journals the same records (in another order); the table sorts them.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from study.errors import StudyError, UsageError
from study.store import atomic_write_json
from study.studies.journal import ResultsJournal
from study.studies.plan import StudiesPlan, study_seed
from study.studies.work import StudyJob, StudyResult, run_study, study_folder

PLAN = "plan.json"
"""File name of the plan in the results folder."""

BACKENDS: tuple[str, ...] = ("process", "ray")
"""Where the studies run."""


class StudiesFailed(StudyError):
    """Some studies raised; the others are journaled and a rerun resumes the rest."""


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


def _init_worker() -> None:
    import torch

    torch.set_num_threads(1)


def _in_processes(jobs: Sequence[StudyJob], workers: int) -> Iterator[StudyResult]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker) as pool:
        futures = {pool.submit(run_study, job): job for job in jobs}
        for future in as_completed(futures):
            job = futures[future]
            exc = future.exception()
            if exc is not None:
                yield StudyResult(job.point, job.study, error=f"the worker failed: {exc!r}")
            else:
                yield future.result()


def _on_ray(jobs: Sequence[StudyJob], workers: int, address: str | None) -> Iterator[StudyResult]:
    try:
        import ray
    except ImportError:
        raise UsageError("the ray backend needs Ray: pip install 'sari-study[ray]'") from None
    address = address or os.environ.get("RAY_ADDRESS") or None
    started = not ray.is_initialized()
    if started:
        options: dict[str, Any] = {"log_to_driver": False, "configure_logging": False}
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, **options)
        else:
            ray.init(address=address, **options)
    try:

        @ray.remote(num_cpus=1, max_retries=0)
        def study_task(job: StudyJob) -> StudyResult:
            import torch

            torch.set_num_threads(1)
            return run_study(job)

        refs = {study_task.remote(job): job for job in jobs}
        waiting = list(refs)
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            job = refs[ready[0]]
            try:
                yield ray.get(ready[0])
            except Exception as exc:
                yield StudyResult(job.point, job.study, error=f"the Ray task failed: {exc!r}")
    finally:
        if started:
            ray.shutdown()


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
    if not jobs:
        results: Iterator[StudyResult] = iter(())
    elif backend == "ray":
        results = _on_ray(jobs, workers, address)
    elif workers == 1:
        results = (run_study(job) for job in jobs)
    else:
        results = _in_processes(jobs, workers)
    failures = []
    try:
        for result in results:
            if result.error is not None:
                failures.append(f"study {result.study} of point {result.point}:\n{result.error}")
            for record in result.records:
                if (record["point"], record["study"], record["n"]) not in journal:
                    journal.append(record)
            if drop and result.error is None:
                shutil.rmtree(study_folder(out, result.point, result.study), ignore_errors=True)
            bar.update(1)
            if on_result is not None:
                on_result(result)
    finally:
        bar.close()
    if failures:
        raise StudiesFailed(
            f"{len(failures)} of {len(jobs)} studies failed in {out} (the others are "
            "journaled; the same command again resumes):\n" + "\n".join(failures)
        )
    return list(journal.records)
