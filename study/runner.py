"""The study runner: simulated participants through a protocol, recorded in a run folder.

:func:`run` creates a run folder (:class:`~study.store.RunStore`) and runs every
participant; :func:`resume` continues a stopped run; :func:`run_participant`
runs one participant into an open store.

Seeds: every random stream comes from ``np.random.SeedSequence`` entropy built
from the run seed, the participant's index and where in the session it is used
(phase index, trial number, model round); nothing global. Models are always
fit from scratch with a seed of their own, so a fit depends only on its data
and its seed.

Resume: a journaled trial is not run again; its interaction is rebuilt from
the recorded steps (and the participant's trust from its recorded outcome and
beta), so the models a resumed run trains are fit on exactly the data of an
uninterrupted run. A model round already committed is only refit when a trial
still to run needs it.

Workers: the store's journal has a single writer, the driver. With
``workers > 1`` (or the Ray backend, :mod:`study.executors`) each participant
runs in a worker that streams every trial, checkpoint and survey back as it is
made, and the driver records it at once; a killed run therefore loses at most
the trials in flight, which a resume runs again from their own seeds. Every
session runs its linear algebra on one thread (:func:`_single_threaded`), so
the numbers do not depend on where it ran.

Sessions: :class:`SessionHooks` decides, before every trial that is not
recorded yet, whether it starts, is skipped (recorded as ``skipped``) or the
session stops (:class:`SessionStopped`), and after it whether it is run again
(a redo: both attempts are kept, the redo under ``<trial_id>-r<n>`` with its
own seed, and only the last attempt feeds the models). A phase whose
``requires`` have no trial that ran for the participant is refused
(:class:`PhaseOrderError`), at the start of a run when a phase selection
leaves them out and at the phase's first trial otherwise.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal
from typing import Protocol as TypingProtocol

import numpy as np
import pandas as pd

from assist.base import Assistant, NoAssist
from assist.bayes import Bayes
from assist.dagger import DAgger, DaggerConfig, DropoutDAgger
from assist.data import Interaction
from assist.sari import SariAssistant, SariConfig
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.errors import StudyError, UsageError
from study.interface import Participant
from study.participants import SimulatedParticipant
from study.protocol import (
    Phase,
    Protocol,
    Survey,
    condition_order,
    load_protocol,
    parse_protocol,
    protocol_sha256,
    trial_schedule,
    with_overrides,
)
from study.store import RunStore
from study.tasks import get_task
from study.trial import TrialResult, run_trial

_SURVEY_TAG = 1_000_001
_MODEL_TAG = 1_000_002
_PARTICIPANT_TAG = 1_000_003


def _seed(*entropy: int) -> int:
    """A 63-bit seed from ``entropy`` (non-negative ints)."""
    state = np.random.SeedSequence(list(entropy)).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & ((1 << 63) - 1)


def _rng(*entropy: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(list(entropy)))


class Sink(TypingProtocol):
    """Where a participant's session goes (a store, or a collector in a worker)."""

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        """Record one finished trial (as :meth:`RunStore.record_trial`)."""

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        """Checkpoint and commit training round ``round``."""

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        """Record the survey answers."""


class _StoreSink:
    def __init__(self, store: RunStore) -> None:
        self.store = store

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        self.store.record_trial(participant, trial_id, seed, steps, row)

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        assistant.save(self.store.model_path(participant, round))
        self.store.commit_model(participant, round)

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        self.store.record_survey(participant, answers)


@dataclass
class _Recorded:
    """What a store already holds of one participant."""

    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    steps: dict[str, pd.DataFrame] = field(default_factory=dict)
    models: set[int] = field(default_factory=set)
    surveyed: bool = False

    @property
    def phases(self) -> set[str]:
        """Phases with a recorded trial that ran (not skipped)."""
        return {str(row["phase"]) for row in self.rows.values() if row.get("outcome") != "skipped"}


def _recorded(store: RunStore, participant: str) -> _Recorded:
    out = _Recorded()
    done = {t for p, t in store.done() if p == participant}
    out.models = {r for p, r in store.models() if p == participant}
    out.surveyed = participant in store.surveyed()
    if not done:
        return out
    trials = store.trials()
    for row in trials[trials["participant"] == participant].to_dict("records"):
        out.rows[str(row["trial_id"])] = {str(k): v for k, v in row.items()}
    steps = store.steps(participant)
    for trial_id, frame in steps.groupby("trial_id", sort=False):
        out.steps[str(trial_id)] = frame.drop(columns=["participant", "trial_id"]).reset_index(
            drop=True
        )
    return out


def _interaction_from_record(row: Mapping[str, Any], steps: pd.DataFrame) -> Interaction:
    """The interaction of a recorded trial, as :meth:`TrialResult.interaction` built it."""
    q_start = np.array([row[f"q_start_{i}"] for i in range(7)], dtype=np.float64)
    if len(steps):
        # C order, as a trial's own arrays: numpy's reductions sum in an order
        # that depends on the memory layout, and the models must not see a difference
        q = np.ascontiguousarray(steps[[f"q_{i}" for i in range(7)]].to_numpy(dtype=np.float64))
        a_h = np.ascontiguousarray(steps[[f"a_h_{i}" for i in range(7)]].to_numpy(dtype=np.float64))
        q_before = np.vstack([q_start[None, :], q[:-1]])
    else:
        q_before, a_h = q_start[None, :], np.zeros((1, 7))
    return Interaction(q=q_before, a_h=a_h, task=str(row["task"]), dt=float(row["dt"]))


def _new_learner(condition: str, seed: int, train: Mapping[str, Any]) -> Assistant:
    if condition in ("sari", "sari_task", "sari_all"):
        return SariAssistant(SariConfig(**{**train.get("sari", {}), "seed": seed}))
    config = DaggerConfig(**{**train.get("dagger", {}), "seed": seed})
    return DropoutDAgger(config) if condition == "dropout" else DAgger(config)


@dataclass
class _Model:
    """One learned assistant of a phase: its current round and the data it is fit on."""

    assistant: Assistant
    round: int | None = None
    data: list[Interaction] | None = None
    seed: int = 0
    fitted: bool = True


@dataclass(frozen=True)
class TrialInfo:
    """What comes next in a session (shown to the experimenter of a real session)."""

    participant: str
    phase: str
    trial_id: str
    index: int
    total: int
    task: str
    condition: str
    repetition: int
    attempt: int


Decision = Literal["start", "skip", "stop"]


class SessionHooks:
    """How a session is driven: the default runs every trial once, unpaced, no survey.

    A real session (:mod:`study.session`) overrides these to let the
    experimenter start, skip, redo or stop, to pace trials to the wall clock and
    to ask the survey.
    """

    paced: bool = False
    gui: bool = False

    def participant(self, scene: Scene) -> Participant | None:
        """The participant, made once the scene exists (e.g. keyboard input reads its window).

        None: the protocol's simulated participant (or the ``human`` given to the runner).
        """
        return None

    def before(self, info: TrialInfo) -> Decision:
        """Before a trial that is not recorded yet: start it, skip it, or stop the session."""
        return "start"

    def after(self, info: TrialInfo, row: Mapping[str, Any]) -> bool:
        """After a trial is recorded: True to run it again (a redo; both are kept)."""
        return False

    def survey(self, participant: str, survey: Survey) -> pd.DataFrame | None:
        """The participant's survey answers (None: no survey)."""
        return None


class SessionStopped(StudyError):
    """The experimenter stopped the session; what ran is recorded and resumable."""


class PhaseOrderError(StudyError):
    """A phase was asked for before the phases it requires ran for this participant."""


def _trial_id(phase: str, k: int, attempt: int) -> str:
    base = f"{phase}-{k:03d}"
    return base if attempt == 0 else f"{base}-r{attempt}"


def _check_phases(
    protocol: Protocol, participant: str, wanted: Sequence[str], ran: set[str]
) -> None:
    """Refuse unknown phases and a selection whose requirements neither ran nor are in it."""
    names = [phase.name for phase in protocol.phases]
    unknown = [name for name in wanted if name not in names]
    if unknown:
        raise UsageError(f"unknown phase(s) {', '.join(unknown)} (phases: {', '.join(names)})")
    for phase in protocol.phases:
        if phase.name in wanted:
            missing = [req for req in phase.requires if req not in ran and req not in wanted]
            if missing:
                raise PhaseOrderError(_order_message(phase, participant, missing))


def _check_started(phase: Phase, participant: str, ran: set[str]) -> None:
    """Refuse to start ``phase`` while a phase it requires has no trial that ran."""
    missing = [req for req in phase.requires if req not in ran]
    if missing:
        raise PhaseOrderError(_order_message(phase, participant, missing))


def _order_message(phase: Phase, participant: str, missing: Sequence[str]) -> str:
    return (
        f"phase {phase.name!r} of {participant} requires {', '.join(map(repr, missing))}, "
        "in which no trial has run for this participant (all skipped or not run yet); "
        "run it first"
    )


def _session(
    protocol: Protocol,
    index: int,
    run_seed: int,
    sink: Sink,
    recorded: _Recorded,
    train: Mapping[str, Any],
    *,
    phases: Sequence[str] | None = None,
    participant: str | None = None,
    human: Participant | None = None,
    hooks: SessionHooks | None = None,
) -> None:
    """Run participant ``index`` through the phases into ``sink``.

    ``phases`` limits the session to some phases; each one's ``requires`` must
    have run before (recorded) or be in the selection. A phase left out still
    contributes its recorded trials to the training data of later phases.
    """
    if participant is None and protocol.participants.simulated is not None:
        who = protocol.participants.ids()[index]
    else:
        who = participant or "the participant"
    _check_phases(protocol, who, _wanted(protocol, phases), recorded.phases)
    context = _Context(
        protocol,
        index,
        run_seed,
        sink,
        recorded,
        train,
        phases,
        participant,
        human,
        hooks or SessionHooks(),
    )
    with _single_threaded(), Scene(protocol.scene_config(), gui=context.hooks.gui) as scene:
        _run_phases(context, scene)


def _wanted(protocol: Protocol, phases: Sequence[str] | None) -> list[str]:
    return [phase.name for phase in protocol.phases] if phases is None else list(phases)


@dataclass
class _Context:
    """What one session runs with (see :func:`_session`)."""

    protocol: Protocol
    index: int
    run_seed: int
    sink: Sink
    recorded: _Recorded
    train: Mapping[str, Any]
    phases: Sequence[str] | None
    participant: str | None
    human: Participant | None
    hooks: SessionHooks


@contextmanager
def _single_threaded() -> Iterator[None]:
    """One BLAS/OpenMP thread and one torch thread for the session, restored after.

    Floating-point results of the linear algebra depend on how many threads
    split a product, so this is what makes a session give the same numbers in
    this process, a spawned worker or a Ray task (which sets its own thread
    environment).
    """
    import torch
    from threadpoolctl import threadpool_limits

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        torch.set_num_threads(before)


def _run_phases(context: _Context, scene: Scene) -> None:
    protocol, index, run_seed = context.protocol, context.index, context.run_seed
    sink, recorded, train, phases = context.sink, context.recorded, context.train, context.phases
    participant, hooks = context.participant, context.hooks
    human = context.hooks.participant(scene) or context.human
    if human is None:
        spec = protocol.participants.simulated
        if spec is None:
            raise UsageError("the runner runs simulated participants only (use `sari session`)")
        participant = protocol.participants.ids()[index]
        human = SimulatedParticipant(
            spec.config(seed=_seed(run_seed, index, _PARTICIPANT_TAG)), protocol.interface.config()
        )
    if participant is None:
        raise UsageError("a session with a given participant needs its pseudonym")
    interface = protocol.interface.config()
    wanted = _wanted(protocol, phases)
    history: list[tuple[str, str, Interaction]] = []  # (phase, task, interaction)
    references: dict[str, list[float]] = {}
    ran: set[str] = set()  # phases with a trial that ran (not skipped)
    started: set[str] = set()
    next_round = 0
    for p, phase in enumerate(protocol.phases):
        active = phase.name in wanted
        order = condition_order(phase, index, protocol.counterbalanced(phase))
        schedule = trial_schedule(phase, order, _rng(run_seed, index, p))
        models: dict[tuple[str, str], _Model] = {}
        counts: dict[tuple[str, str], int] = {}
        bayes: Bayes | None = None
        for k, (condition, task_name, repetition) in enumerate(schedule):
            if not active and _trial_id(phase.name, k, 0) not in recorded.rows:
                continue
            scope = phase.scope_of(condition)
            model: _Model | None = None
            if scope is not None:
                key = (condition, task_name if scope == "task" else "")
                model = models.get(key)
                n_run = counts.get((condition, task_name), 0)
                due = model is None or (
                    phase.retrain_every > 0 and n_run > 0 and n_run % phase.retrain_every == 0
                )
                if due:
                    data = [
                        inter
                        for ph, tk, inter in history
                        if scope == "all"
                        or (scope == "task" and tk == task_name)
                        or (scope == "phase" and ph == phase.name)
                    ]
                    if model is None:
                        model = _Model(_new_learner(condition, 0, train))
                        models[key] = model
                    if data:
                        model.round = next_round
                        next_round += 1
                        model.data = data
                        model.seed = _seed(run_seed, index, _MODEL_TAG, model.round)
                        model.fitted = False
                        if model.round not in recorded.models:
                            _fit(model, condition, train)
                            sink.save_model(participant, model.round, model.assistant)
            refs = references.get(task_name, [])
            reference = float(np.mean(refs)) if refs else float("nan")
            attempt = 0
            last: tuple[bool, float, Interaction] | None = None
            while True:
                trial_id = _trial_id(phase.name, k, attempt)
                extra = (attempt,) if attempt else ()
                seed = _seed(run_seed, index, p, k, *extra)
                if trial_id in recorded.rows:
                    row = recorded.rows[trial_id]
                    if row.get("outcome") != "skipped":
                        steps = recorded.steps.get(trial_id, pd.DataFrame())
                        beta = float(np.mean(steps["beta"])) if len(steps) else 0.0
                        human.end_trial(bool(row["success"]), assisted=beta > 0.05)
                        last = (
                            bool(row["success"]),
                            float(row["duration_s"]),
                            _interaction_from_record(row, steps),
                        )
                    attempt += 1
                    if _trial_id(phase.name, k, attempt) in recorded.rows:
                        continue
                    break  # a trial recorded on another day stands as it is
                if phase.name not in started:
                    _check_started(phase, participant, ran)
                    started.add(phase.name)
                info = TrialInfo(
                    participant,
                    phase.name,
                    trial_id,
                    k,
                    len(schedule),
                    task_name,
                    condition,
                    repetition,
                    attempt,
                )
                decision = hooks.before(info)
                if decision == "stop":
                    raise SessionStopped(
                        f"session of {participant} stopped before {trial_id}; what ran "
                        "is recorded and the session can be resumed"
                    )
                if decision == "skip":
                    row = _skipped_row(info)
                    sink.record_trial(participant, trial_id, seed, pd.DataFrame(), row)
                    break
                assistant = _assistant(model, condition, scene, phase, bayes, train)
                if isinstance(assistant, Bayes):
                    bayes = assistant
                t0 = time.perf_counter()
                result: TrialResult = run_trial(
                    scene,
                    get_task(task_name),
                    human,
                    assistant,
                    SafetyFilter(),
                    rng=_rng(run_seed, index, p, k, *extra),
                    interface=interface,
                    paced=hooks.paced,
                )
                wall = time.perf_counter() - t0
                row = {
                    **result.trial_row(k, reference),
                    "duration_s": result.duration_s,
                    "phase": phase.name,
                    "condition": condition,
                    "repetition": repetition,
                    "attempt": attempt,
                    "model_round": -1 if model is None or model.round is None else model.round,
                    **result.metrics(reference),
                    "wall_duration_s": wall,
                }
                frame = result.step_frame()
                frame.insert(0, "trial", k)
                sink.record_trial(participant, trial_id, seed, frame, row)
                last = (result.success, result.duration_s, result.interaction())
                if not hooks.after(info, row):
                    break
                attempt += 1
            if last is None:
                continue  # skipped: no data, no reference, no count
            ran.add(phase.name)
            success, duration, interaction = last
            history.append((phase.name, task_name, interaction))
            counts[condition, task_name] = counts.get((condition, task_name), 0) + 1
            if condition == "noassist" and success:
                references.setdefault(task_name, []).append(duration)
    survey = protocol.survey
    if survey is None or recorded.surveyed or protocol.phases[-1].name not in wanted:
        return
    if survey.synthetic:
        rng = _rng(run_seed, index, _SURVEY_TAG)
        answers: pd.DataFrame | None = pd.DataFrame(
            [
                {
                    "scale": scale,
                    "item": f"{scale}_{i + 1}",
                    "value": float(rng.integers(survey.low, survey.high + 1)),
                    "synthetic": True,
                }
                for scale, n in survey.scales.items()
                for i in range(n)
            ]
        )
    else:
        answers = hooks.survey(participant, survey)
    if answers is not None:
        sink.record_survey(participant, answers)


def _skipped_row(info: TrialInfo) -> dict[str, Any]:
    return {
        "trial": info.index,
        "task": info.task,
        "outcome": "skipped",
        "success": float("nan"),
        "duration_s": 0.0,
        "phase": info.phase,
        "condition": info.condition,
        "repetition": info.repetition,
        "attempt": info.attempt,
    }


def _assistant(
    model: _Model | None,
    condition: str,
    scene: Scene,
    phase: Phase,
    bayes: Bayes | None,
    train: Mapping[str, Any],
) -> Assistant:
    if model is not None:
        if not model.fitted:
            _fit(model, condition, train)
        return model.assistant
    if condition == "bayes":
        if bayes is None:
            goals = np.array([scene.goal_configuration(g) for g in phase.known_goals])
            bayes = Bayes(goals, list(phase.known_goals))
        return bayes
    return NoAssist()


def _fit(model: _Model, condition: str, train: Mapping[str, Any]) -> None:
    model.assistant = _new_learner(condition, model.seed, train)
    model.assistant.fit(model.data or [])
    model.fitted = True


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
    _session(
        protocol,
        index,
        run_seed,
        _StoreSink(store),
        _recorded(store, pseudonym),
        train or {},
        phases=phases,
        participant=participant,
        human=human,
        hooks=hooks,
    )


class RunFailed(StudyError):
    """Some participants of a run raised; the others were recorded."""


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

    def close(self) -> None:
        self.trials.close()
        self.people.close()


class _CountingSink(_StoreSink):
    def __init__(self, store: RunStore, progress: _Progress) -> None:
        super().__init__(store)
        self.progress = progress

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        super().record_trial(participant, trial_id, seed, steps, row)
        self.progress.trials.update(1)


def _record(store: RunStore, message: tuple[Any, ...]) -> None:
    kind = message[0]
    if kind == "trial":
        store.record_trial(*message[2:])
    elif kind == "model":
        _, _, participant, round, data, extra = message
        path = store.model_path(participant, round)
        path.write_bytes(data)
        if extra is not None:
            path.with_suffix(".json").write_bytes(extra)
        store.commit_model(participant, round)
    elif kind == "survey":
        store.record_survey(message[2], message[3])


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
    from study.executors import BACKENDS, Job, process_messages, ray_messages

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
    recorded = {i: _recorded(store, ids[i]) for i in range(count)}
    for i in range(count):
        bars.trials.update(sum(1 for _ in recorded[i].rows))
    try:
        if backend == "process" and workers == 1:
            for index in range(count):
                try:
                    _session(
                        protocol,
                        index,
                        run_seed,
                        _CountingSink(store, bars),
                        recorded[index],
                        train,
                        phases=phases,
                    )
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
                if message[0] == "done":
                    bars.people.update(1)
                    if message[2] is not None:
                        failures.append(f"participant {ids[message[1]]}:\n{message[2]}")
                    continue
                _record(store, message)
                if message[0] == "trial":
                    bars.trials.update(1)
    finally:
        bars.close()
    store.finalize()
    if failures:
        raise RunFailed(
            f"{len(failures)} participant(s) failed in {store.folder} (the others are "
            "recorded; `sari resume` re-runs what is missing):\n" + "\n".join(failures)
        )
    return store.folder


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
        train: Learner config overrides (see :func:`run_participant`).
        progress: Show tqdm bars (default: when stderr is a terminal).

    Returns:
        The run folder.

    Raises:
        RunFailed: If a participant raised (after the others ran and the tables
            were written).
    """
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
        "train": dict(train or {}),
    }
    if backend not in ("process", "ray"):
        raise UsageError(f"unknown backend {backend!r} (choices: process, ray)")
    if phases is not None:
        _check_phases(protocol, "every participant", list(phases), set())
    store = RunStore.create(out, meta, protocol_sha256(protocol))
    return _run_all(
        store,
        protocol,
        workers,
        backend,
        address=address,
        phases=phases,
        progress=progress,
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
    store = RunStore.open(folder)
    protocol = parse_protocol(store.meta["protocol"], str(Path(folder) / "meta.json"))
    store = RunStore.open(folder, expected_sha=protocol_sha256(protocol))
    return _run_all(
        store, protocol, workers, backend, address=address, phases=phases, progress=progress
    )
