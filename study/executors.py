"""Where participants run: this process, a pool of spawned processes, or Ray tasks.

Every backend runs one participant per job and streams that participant's
records back one at a time (a trial, a checkpoint, the survey, then ``done``)
through a queue; only the driver writes the run folder, in arrival order. So a
killed run loses at most the trials in flight, and, since every record carries
its own seeds and the store orders its tables by participant then journal
order, the files a run ends with do not depend on the backend or on how many
workers interleave.

A job is a :class:`Job`: the protocol as plain data (it crosses a process
boundary), the participant's index, the run seed, what the store already holds
of that participant, the learner overrides and the phases to run.
"""

from __future__ import annotations

import os
import queue as queue_module
import tempfile
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import pandas as pd

from study.errors import UsageError

if TYPE_CHECKING:
    from assist.base import Assistant
    from study.runner import _Recorded

Backend = Literal["inline", "process", "ray"]
BACKENDS: tuple[str, ...] = ("process", "ray")

Message = tuple[Any, ...]
"""``("trial", index, participant, trial_id, seed, steps, row)``,
``("model", index, participant, round, weights, sidecar)``,
``("survey", index, participant, answers)`` or ``("done", index, traceback | None)``."""


@dataclass(frozen=True)
class Job:
    """One participant's session, as data that pickles."""

    protocol: dict[str, Any]
    index: int
    run_seed: int
    recorded: _Recorded
    train: dict[str, Any]
    phases: tuple[str, ...] | None = None


class QueueSink:
    """A :class:`study.runner.Sink` that sends each record to the driver as it is made."""

    def __init__(self, index: int, put: Callable[[Message], None]) -> None:
        self.index = index
        self.put = put

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        """Send one finished trial."""
        self.put(("trial", self.index, participant, trial_id, seed, steps, dict(row)))

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        """Send a checkpoint as the bytes of its files."""
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "model.pt"
            assistant.save(path)
            sidecar = path.with_suffix(".json")
            extra = sidecar.read_bytes() if sidecar.is_file() else None
            self.put(("model", self.index, participant, round, path.read_bytes(), extra))

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        """Send the survey answers."""
        self.put(("survey", self.index, participant, answers))


def run_job(job: Job, put: Callable[[Message], None]) -> None:
    """Run ``job`` in this process, sending its records and then ``done`` through ``put``."""
    from study.protocol import parse_protocol
    from study.runner import _session

    error: str | None = None
    try:
        _session(
            parse_protocol(job.protocol),
            job.index,
            job.run_seed,
            QueueSink(job.index, put),
            job.recorded,
            job.train,
            phases=job.phases,
        )
    except Exception:
        error = traceback.format_exc()
    put(("done", job.index, error))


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
    """Messages until every job in ``pending`` said ``done``.

    ``alive`` reports jobs that ended without a ``done`` (a worker that died):
    they are turned into a ``done`` with the reason, after the queue is empty.
    """
    while pending:
        try:
            message = get(0.5)
        except queue_module.Empty:
            for index, reason in alive().items():
                if index in pending:
                    pending.discard(index)
                    yield ("done", index, reason)
            continue
        if message[0] == "done":
            pending.discard(int(message[1]))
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
                    out[index] = f"the worker process failed: {exc!r}"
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
