"""The study runner: simulated participants through a protocol, recorded in a run folder.

:func:`run` creates a run folder (:class:`~study.store.RunStore`) and runs every
participant; :func:`resume` continues a stopped run; :func:`run_participant`
runs one participant into an open store. One participant's session is a
:class:`~study.run.participant.ParticipantSession`.

Seeds come from the run seed, the participant's index and where in the session
they are used (:mod:`study.run.seeds`); nothing global. Models are fit from
scratch with a seed of their own, so a fit depends only on its data and its seed.

Resume: a journaled trial is not run again; its interaction is rebuilt from
the recorded steps (:mod:`study.run.stored_trials`), so the models a resumed run
trains are fit on exactly the data of an uninterrupted run. A model round
already committed is only refit when a trial still to run needs it.

Workers: the store's journal has a single writer, the driver. With
``workers > 1`` (or the Ray backend, :mod:`study.run.executors`) each participant
runs in a worker that streams every trial, checkpoint and survey back as it is
made (:mod:`study.run.messages`), and the driver records it at once; a killed
run therefore loses at most the trials in flight, which a resume runs again
from their own seeds.
"""

from __future__ import annotations

import sys
import traceback
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from analysis.plan import plan_sha256
from study.errors import StudyError, UsageError
from study.protocol import (
    Protocol,
    load_protocol,
    parse_protocol,
    protocol_sha256,
    trial_schedule,
    with_overrides,
)
from study.protocol.scene import check_reachable
from study.run.finished import mark_finished
from study.run.learners import DEFAULT_PROFILE
from study.run.messages import Done, StoreSink, TrialRecord, record
from study.run.participant import ParticipantSession
from study.run.session_hooks import SessionHooks, check_phases
from study.run.stored_trials import recorded_of
from study.store import RunStore
from study.store.integrity import check_resumable
from study.trial.teleop import Participant


class RunFailed(StudyError):
    """Some participants of a run raised; the others were recorded."""


def run_participant(
    protocol: Protocol,
    index: int,
    store: RunStore,
    run_seed: int,
    *,
    train: Mapping[str, Any] | None = None,
    phases: Sequence[str] | None = None,
    participant: str | None = None,
    human: Participant | None = None,
    hooks: SessionHooks | None = None,
) -> None:
    """Run participant ``index`` through the phases, recording into ``store`` trial by trial.

    Trials already journaled in ``store`` are not run again (see the module docstring).

    Args:
        protocol: The protocol.
        index: 0-based participant index; with a simulated participant its
            pseudonym is ``protocol.participants.ids()[index]``. It also seeds the
            participant's streams and picks its row of the Latin square.
        store: The open run store.
        run_seed: The run seed.
        train: Learner config overrides, ``{"sari": {...SariConfig fields},
            "dagger": {...DaggerConfig fields}}`` (e.g. fewer steps for tests).
        phases: Run only these phases (default: all). Each one's ``requires``
            must be recorded already or be in the selection.
        participant: Pseudonym of a given ``human`` (a real participant).
        human: A participant to run instead of the protocol's simulated one.
        hooks: How trials are started, redone or stopped (default: every trial
            once, unpaced).

    Raises:
        PhaseOrderError: If a phase would start before a phase it requires ran.
        SessionStopped: If ``hooks`` stopped the session.
    """
    pseudonym = participant or protocol.participants.ids()[index]
    ParticipantSession(
        protocol,
        index,
        run_seed,
        StoreSink(store),
        recorded_of(store, pseudonym),
        train or {},
        phases=phases,
        participant=participant,
        human=human,
        hooks=hooks,
    ).run()


class _Progress:
    """tqdm bars over trials and participants (quiet when stderr is not a terminal)."""

    def __init__(self, protocol: Protocol, count: int, enabled: bool | None) -> None:
        from tqdm import tqdm

        per = sum(
            len(trial_schedule(ph, list(ph.conditions), np.random.default_rng(0)))
            for ph in protocol.phases
        )
        disable = None if enabled is None else not enabled
        self.trials = tqdm(total=per * count, desc="trials", unit="trial", disable=disable)
        self.people = tqdm(total=count, desc="participants", unit="p", disable=disable)

    def count_trial(self) -> None:
        self.trials.update(1)

    def close(self) -> None:
        self.trials.close()
        self.people.close()


def _run_all(
    store: RunStore,
    protocol: Protocol,
    workers: int,
    backend: str = "process",
    *,
    address: str | None = None,
    phases: Sequence[str] | None = None,
    progress: bool | None = None,
) -> Path:
    from study.run.executors import BACKENDS, Job, process_messages, ray_messages

    if backend not in BACKENDS:
        raise UsageError(f"unknown backend {backend!r} (choices: {', '.join(BACKENDS)})")
    if workers < 1:
        raise UsageError(f"workers must be >= 1, got {workers}")
    run_seed = int(store.meta["seed"])
    train: dict[str, Any] = dict(store.meta.get("train") or {})
    count = int(store.meta.get("participants", protocol.participants.count))
    ids = protocol.participants.ids()
    failures: list[str] = []
    bars = _Progress(protocol, count, progress)
    recorded = {i: recorded_of(store, ids[i]) for i in range(count)}
    for i in range(count):
        bars.trials.update(len(recorded[i].rows))
    try:
        if backend == "process" and workers == 1:
            sink = StoreSink(store, on_trial=bars.count_trial)
            for index in range(count):
                try:
                    ParticipantSession(
                        protocol, index, run_seed, sink, recorded[index], train, phases=phases
                    ).run()
                except Exception:
                    failures.append(f"participant {ids[index]}:\n{traceback.format_exc()}")
                bars.people.update(1)
        else:
            data = protocol.model_dump(mode="json")
            picked = tuple(phases) if phases is not None else None
            jobs = [Job(data, i, run_seed, recorded[i], train, picked) for i in range(count)]
            messages = (
                process_messages(jobs, workers)
                if backend == "process"
                else ray_messages(jobs, workers, address)
            )
            for message in messages:
                if isinstance(message, Done):
                    bars.people.update(1)
                    if message.error is not None:
                        failures.append(f"participant {ids[message.index]}:\n{message.error}")
                    continue
                record(store, message)
                if isinstance(message, TrialRecord):
                    bars.trials.update(1)
    finally:
        bars.close()
    store.finalize()
    if failures:
        raise RunFailed(
            f"{len(failures)} participant(s) failed in {store.folder} (the others are "
            "recorded; `sari resume` re-runs what is missing):\n" + "\n".join(failures)
        )
    mark_finished(store.folder, len(store.done()))
    return store.folder


def _refuse_in_spawned_worker(what: str) -> None:
    """End a spawned worker that re-imported an unguarded script, with one line that says why.

    A worker process started with *spawn* runs the script that started the run
    again, as the module ``__mp_main__``, before it takes any work; a
    module-level call to :func:`run` there would start the same run again in
    every worker. While that happens, ``__mp_main__`` is a module of its own
    (it becomes ``__main__`` only once the script has run).
    """
    mp_main = sys.modules.get("__mp_main__")
    if mp_main is not None and sys.modules.get("__main__") is not mp_main:
        raise SystemExit(
            f"sari: {what}() was called while a worker process imported the script that "
            f'started the run; put the call under `if __name__ == "__main__":`'
        )


def run(
    protocol_path: str | Path | Protocol,
    out: str | Path,
    participants: int | None = None,
    workers: int = 1,
    seed: int | None = None,
    *,
    backend: str = "process",
    address: str | None = None,
    phases: Sequence[str] | None = None,
    train: Mapping[str, Any] | None = None,
    progress: bool | None = None,
) -> Path:
    """Run a protocol's simulated participants into a new run folder ``out``.

    A script that calls this with ``workers > 1`` must do so under
    ``if __name__ == "__main__":`` (the workers are spawned and re-import it).

    Args:
        protocol_path: A protocol file (or a loaded :class:`Protocol`).
        out: The run folder (must not hold a run yet).
        participants: Run this many participants (default: the protocol's count).
        workers: Parallel participants (``process`` with 1: in this process).
        seed: Run seed (default: the protocol's seed).
        backend: ``process`` (spawned processes on this machine) or ``ray``.
        address: Ray cluster to join (default: ``RAY_ADDRESS``, else a local
            instance with ``workers`` CPUs).
        phases: Run only these phases (see :func:`run_participant`).
        train: Learner config overrides (see :func:`run_participant`), and under
            ``"profile"`` the learned assistant's training profile
            (:data:`study.run.learners.TRAINING_PROFILES`; default
            :data:`~study.run.learners.DEFAULT_PROFILE`, recorded in ``meta.json``).
        progress: Show tqdm bars (default: when stderr is a terminal).

    Returns:
        The run folder.

    Raises:
        UsageError, ProtocolError: For arguments or a scene that cannot run, before
            the folder is created.
        RunFailed: If a participant raised (after the others ran and the tables
            were written); the folder can be resumed once the cause is fixed.
    """
    _refuse_in_spawned_worker("run")
    if workers < 1:
        raise UsageError(f"workers must be >= 1, got {workers}")
    if backend not in ("process", "ray"):
        raise UsageError(f"unknown backend {backend!r} (choices: process, ray)")
    if seed is not None and not 0 <= seed < 2**63:
        raise UsageError(f"seed must be a non-negative 64-bit integer, got {seed}")
    protocol = (
        protocol_path if isinstance(protocol_path, Protocol) else load_protocol(protocol_path)
    )
    if protocol.participants.simulated is None:
        raise UsageError("`sari run` runs simulated participants; use `sari session` for people")
    if participants is not None:
        if participants < 1:
            raise UsageError(f"participants must be >= 1, got {participants}")
        protocol = with_overrides(protocol, **{"participants.simulated.count": participants})
    run_seed = protocol.seed if seed is None else seed
    meta = {
        "protocol": protocol.model_dump(mode="json"),
        "seed": run_seed,
        "participants": protocol.participants.count,
        # the training profile is recorded, so a resume trains as this run did
        "train": {"profile": DEFAULT_PROFILE, **(train or {})},
    }
    if protocol.analysis is not None:  # the registered plan's identity, read by the report
        meta["plan_sha256"] = plan_sha256(protocol.plan)
    if phases is not None:
        check_phases(protocol, "every participant", list(phases), set())
    check_reachable(protocol.scene, protocol.source)  # the checks that need the arm
    store = RunStore.create(out, meta, protocol_sha256(protocol))
    return _run_all(
        store, protocol, workers, backend, address=address, phases=phases, progress=progress
    )


def resume(
    folder: str | Path,
    workers: int = 1,
    *,
    backend: str = "process",
    address: str | None = None,
    phases: Sequence[str] | None = None,
    progress: bool | None = None,
) -> Path:
    """Continue the stopped run in ``folder`` with its recorded protocol and seed.

    Args:
        folder: The run folder.
        workers: Parallel participants (as :func:`run`).
        backend: ``process`` or ``ray`` (as :func:`run`); any backend can
            resume a run started on another.
        address: Ray cluster to join.
        phases: Run only these phases (default: all that are missing).
        progress: Show tqdm bars (default: when stderr is a terminal).
    """
    _refuse_in_spawned_worker("resume")
    check_resumable(folder)  # the shared integrity check: damage named with the next step
    store = RunStore.open(folder)
    protocol = parse_protocol(store.meta["protocol"], str(Path(folder) / "meta.json"))
    store = RunStore.open(folder, expected_sha=protocol_sha256(protocol))
    return _run_all(
        store, protocol, workers, backend, address=address, phases=phases, progress=progress
    )
