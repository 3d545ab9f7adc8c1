"""Where participants run: this process, a pool of spawned processes, or Ray tasks.

Every backend runs one participant per job and streams that participant's
records back one at a time (the typed records of :mod:`study.run.messages`,
then a :class:`~study.run.messages.Done`) through a queue; only the driver
writes the run folder, in arrival order. So a killed run loses at most the
trials in flight, and, since every record carries its own seeds and the store
orders its tables by participant then journal order, the files a run ends
with do not depend on the backend or on how many workers interleave.

A job is a :class:`Job`: the protocol as plain data (it crosses a process
boundary), the participant's index, the run seed, what the store already holds
of that participant, the learner overrides and the phases to run.
"""

from __future__ import annotations

import os
import queue as queue_module
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from study.errors import UsageError
from study.run.messages import Done, Message, QueueSink
from study.run.stored_trials import Recorded

BACKENDS: tuple[str, ...] = ("process", "ray")
_GUARD_HINT = (
    " (a spawned worker re-imports the script that started the run: a script must call"
    ' run() under `if __name__ == "__main__":`)'
)
"""Where the participants of a run with more than one worker (or Ray) run."""


@dataclass(frozen=True)
class Job:
    """One participant's session, as data that pickles.

    Attributes:
        protocol: The protocol as plain data (``Protocol.model_dump(mode="json")``).
        index: The participant's index.
        run_seed: The run seed.
        recorded: What the store already holds of the participant.
        train: Learner config overrides.
        phases: The phases to run (None: all).
    """

    protocol: dict[str, Any]
    index: int
    run_seed: int
    recorded: Recorded
    train: dict[str, Any]
    phases: tuple[str, ...] | None = None


def run_job(job: Job, put: Callable[[Message], None]) -> None:
    """Run ``job`` in this process, sending its records and then :class:`Done` through ``put``."""
    from study.protocol import parse_protocol
    from study.run.participant import ParticipantSession

    error: str | None = None
    try:
        ParticipantSession(
            parse_protocol(job.protocol),
            job.index,
            job.run_seed,
            QueueSink(job.index, put),
            job.recorded,
            job.train,
            phases=job.phases,
        ).run()
    except Exception:
        error = traceback.format_exc()
    put(Done(job.index, error))


# ------------------------------------------------------------------ process pool

_QUEUE: Any = None  # the driver's queue, set in each worker process by _init_worker


def _init_worker(q: Any) -> None:
    global _QUEUE
    import torch

    torch.set_num_threads(1)
    _QUEUE = q


def _process_job(job: Job) -> None:
    run_job(job, _QUEUE.put)


def _drain(
    get: Callable[[float], Message],
    pending: set[int],
    alive: Callable[[], dict[int, str]],
) -> Iterator[Message]:
    """Messages until every job in ``pending`` said :class:`Done`.

    ``alive`` reports jobs that ended without a :class:`Done` (a worker that died):
    they are turned into one with the reason, after the queue is empty.
    """
    while pending:
        try:
            message = get(0.5)
        except queue_module.Empty:
            for index, reason in alive().items():
                if index in pending:
                    pending.discard(index)
                    yield Done(index, reason)
            continue
        if isinstance(message, Done):
            pending.discard(message.index)
        yield message


def process_messages(jobs: Sequence[Job], workers: int) -> Iterator[Message]:
    """Run ``jobs`` on ``workers`` spawned processes; yield their messages as they come."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    q = ctx.Queue()
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_init_worker, initargs=(q,)
    ) as pool:
        futures: dict[int, Future[None]] = {
            job.index: pool.submit(_process_job, job) for job in jobs
        }

        def ended() -> dict[int, str]:
            out = {}
            for index, future in futures.items():
                if future.done() and future.exception() is not None:
                    exc = future.exception()
                    out[index] = f"the worker process failed: {exc!r}" + (
                        _GUARD_HINT if isinstance(exc, BrokenProcessPool) else ""
                    )
            return out

        yield from _drain(lambda t: q.get(timeout=t), {job.index for job in jobs}, ended)


# ------------------------------------------------------------------ Ray


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise UsageError(
            "the ray backend needs Ray: pip install 'sari-study[ray]' (or pip install ray)"
        ) from None
    return ray


def ray_messages(
    jobs: Sequence[Job], workers: int, address: str | None = None
) -> Iterator[Message]:
    """Run ``jobs`` as Ray tasks; yield their messages as they come.

    Without ``address`` (and no ``RAY_ADDRESS``), a local Ray instance with
    ``workers`` CPUs is started and shut down afterwards; with it, the jobs run on
    that cluster, whose nodes must have this project installed.
    """
    ray = _import_ray()
    from ray.util.queue import Queue

    address = address or os.environ.get("RAY_ADDRESS") or None
    started = not ray.is_initialized()
    if started:
        if address is None:
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
            )
        else:
            ray.init(address=address, log_to_driver=False, configure_logging=False)
    try:
        q = Queue()

        @ray.remote(num_cpus=1, max_retries=0)
        def participant_task(job: Job, q: Any) -> None:
            import torch

            torch.set_num_threads(1)
            run_job(job, q.put)

        refs = {job.index: participant_task.remote(job, q) for job in jobs}

        def ended() -> dict[int, str]:
            out = {}
            for index, ref in refs.items():
                ready, _ = ray.wait([ref], timeout=0)
                if ready:
                    try:
                        ray.get(ref)
                    except Exception as exc:
                        out[index] = f"the Ray task failed: {exc!r}"
            return out

        yield from _drain(lambda t: q.get(timeout=t), {job.index for job in jobs}, ended)
        q.shutdown()
    finally:
        if started:
            ray.shutdown()
