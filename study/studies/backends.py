"""Where the studies of a study of studies run: here, on spawned processes, or on Ray.

:func:`backend_of` starts a backend and gives a :data:`Dispatch`: it runs a
batch of :class:`~study.studies.work.StudyJob` and yields each
:class:`~study.studies.work.StudyResult` as it finishes (a worker's crash is a
result with an error, never an exception), for as long as its block runs, so
the rounds of a plan sized by its precision share one pool.
:func:`journal_results` journals what comes back, by the driver alone.

Backends: ``process`` with one worker runs the studies here, one after the
other; with more, on a pool of spawned processes; ``ray`` runs each study as a
Ray task (one CPU, torch on one thread) on a local instance or the cluster at
``address`` (whose nodes must see the results folder: a shared file system).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from study.errors import StudyError, UsageError
from study.studies.journal import ResultsJournal
from study.studies.work import StudyJob, StudyResult, run_study, study_folder

BACKENDS: tuple[str, ...] = ("process", "ray")
"""Where the studies run."""


class StudiesFailed(StudyError):
    """Some studies raised; the others are journaled and a rerun resumes the rest."""


def _init_worker() -> None:
    import torch

    torch.set_num_threads(1)


Runner = Callable[[StudyJob], StudyResult]
"""What runs one study (:func:`~study.studies.work.run_study`; tests hand in a cheap one)."""

Dispatch = Callable[[Sequence[StudyJob]], Iterator[StudyResult]]
"""Runs a batch of jobs on a backend, yielding each result as it finishes."""


@contextmanager
def backend_of(
    workers: int, backend: str, address: str | None, runner: Runner = run_study
) -> Iterator[Dispatch]:
    """A :data:`Dispatch` on ``backend``, kept up (pool, Ray) for as long as the block runs."""
    if backend == "ray":
        with _on_ray(workers, address, runner) as dispatch:
            yield dispatch
    elif workers == 1:
        yield lambda jobs: (runner(job) for job in jobs)
    else:
        with _in_processes(workers, runner) as dispatch:
            yield dispatch


@contextmanager
def _in_processes(workers: int, runner: Runner) -> Iterator[Dispatch]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker) as pool:

        def dispatch(jobs: Sequence[StudyJob]) -> Iterator[StudyResult]:
            futures = {pool.submit(runner, job): job for job in jobs}
            for future in as_completed(futures):
                job = futures[future]
                exc = future.exception()
                if exc is not None:
                    yield StudyResult(job.point, job.study, error=f"the worker failed: {exc!r}")
                else:
                    yield future.result()

        yield dispatch


@contextmanager
def _on_ray(workers: int, address: str | None, runner: Runner) -> Iterator[Dispatch]:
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
            return runner(job)

        def dispatch(jobs: Sequence[StudyJob]) -> Iterator[StudyResult]:
            refs = {study_task.remote(job): job for job in jobs}
            waiting = list(refs)
            while waiting:
                ready, waiting = ray.wait(waiting, num_returns=1)
                job = refs[ready[0]]
                try:
                    yield ray.get(ready[0])
                except Exception as exc:
                    yield StudyResult(job.point, job.study, error=f"the Ray task failed: {exc!r}")

        yield dispatch
    finally:
        if started:
            ray.shutdown()


def journal_results(
    results: Iterable[StudyResult],
    journal: ResultsJournal,
    out: Path,
    *,
    drop: bool,
    bar: Any,
    on_result: Callable[[StudyResult], None] | None,
) -> list[str]:
    """Journal the records of each result as it comes (only those the journal lacks).

    Returns:
        One message per failed study.
    """
    failures = []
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
    return failures


def failed(out: Path, failures: Sequence[str], jobs: int) -> StudiesFailed:
    """The error of ``failures`` among ``jobs`` studies run into ``out``."""
    return StudiesFailed(
        f"{len(failures)} of {jobs} studies failed in {out} (the others are "
        "journaled; the same command again resumes):\n" + "\n".join(failures)
    )
