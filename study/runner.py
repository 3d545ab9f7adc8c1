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

Workers: the store's journal has a single writer, so with ``workers > 1`` each
participant runs in a spawned process that collects its trials and checkpoints
and returns them; the parent records them. A participant's work is recorded
when it finishes (or fails), so a killed parallel run loses the participants
in flight, which a resume runs again.
"""

from __future__ import annotations

import multiprocessing
import tempfile
import time
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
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
from study.participants import SimulatedParticipant
from study.protocol import (
    Protocol,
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
class _Collector:
    """Collects a worker's records in order, for the parent to write."""

    ops: list[tuple[Any, ...]] = field(default_factory=list)

    def record_trial(
        self,
        participant: str,
        trial_id: str,
        seed: int,
        steps: pd.DataFrame,
        row: Mapping[str, object],
    ) -> None:
        self.ops.append(("trial", participant, trial_id, seed, steps, dict(row)))

    def save_model(self, participant: str, round: int, assistant: Assistant) -> None:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "model.pt"
            assistant.save(path)
            sidecar = path.with_suffix(".json")
            extra = sidecar.read_bytes() if sidecar.is_file() else None
            self.ops.append(("model", participant, round, path.read_bytes(), extra))

    def record_survey(self, participant: str, answers: pd.DataFrame) -> None:
        self.ops.append(("survey", participant, answers))


def _replay(store: RunStore, ops: Sequence[tuple[Any, ...]]) -> None:
    for op in ops:
        if op[0] == "trial":
            store.record_trial(*op[1:])
        elif op[0] == "model":
            _, participant, round, data, extra = op
            path = store.model_path(participant, round)
            path.write_bytes(data)
            if extra is not None:
                path.with_suffix(".json").write_bytes(extra)
            store.commit_model(participant, round)
        else:
            store.record_survey(op[1], op[2])


@dataclass
class _Recorded:
    """What a store already holds of one participant."""

    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    steps: dict[str, pd.DataFrame] = field(default_factory=dict)
    models: set[int] = field(default_factory=set)
    surveyed: bool = False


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
        q = steps[[f"q_{i}" for i in range(7)]].to_numpy(dtype=np.float64)
        a_h = steps[[f"a_h_{i}" for i in range(7)]].to_numpy(dtype=np.float64)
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


def _session(
    protocol: Protocol,
    index: int,
    run_seed: int,
    sink: Sink,
    recorded: _Recorded,
    train: Mapping[str, Any],
) -> None:
    """Run participant ``index`` through every phase into ``sink``."""
    spec = protocol.participants.simulated
    if spec is None:
        raise UsageError("the runner runs simulated participants only (use `sari session`)")
    participant = protocol.participants.ids()[index]
    config = spec.config(seed=_seed(run_seed, index, _PARTICIPANT_TAG))
    interface = protocol.interface.config()
    human = SimulatedParticipant(config, interface)
    history: list[tuple[str, str, Interaction]] = []  # (phase, task, interaction)
    references: dict[str, list[float]] = {}
    next_round = 0
    with Scene(protocol.scene_config()) as scene:
        for p, phase in enumerate(protocol.phases):
            order = condition_order(phase, index, protocol.counterbalanced(phase))
            schedule = trial_schedule(phase, order, _rng(run_seed, index, p))
            models: dict[tuple[str, str], _Model] = {}
            counts: dict[tuple[str, str], int] = {}
            bayes: Bayes | None = None
            for k, (condition, task_name, repetition) in enumerate(schedule):
                trial_id = f"{phase.name}-{k:03d}"
                done = trial_id in recorded.rows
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
                assistant: Assistant
                if model is not None:
                    if not done and not model.fitted:
                        _fit(model, condition, train)
                    assistant = model.assistant
                elif condition == "bayes":
                    if bayes is None:
                        goals = np.array([scene.goal_configuration(g) for g in phase.known_goals])
                        bayes = Bayes(goals, list(phase.known_goals))
                    assistant = bayes
                else:
                    assistant = NoAssist()
                refs = references.get(task_name, [])
                reference = float(np.mean(refs)) if refs else float("nan")
                seed = _seed(run_seed, index, p, k)
                if done:
                    row = recorded.rows[trial_id]
                    steps = recorded.steps.get(trial_id, pd.DataFrame())
                    interaction = _interaction_from_record(row, steps)
                    success = bool(row["success"])
                    duration = float(row["duration_s"])
                    beta = float(np.mean(steps["beta"])) if len(steps) else 0.0
                    human.end_trial(success, assisted=beta > 0.05)
                else:
                    t0 = time.perf_counter()
                    result: TrialResult = run_trial(
                        scene,
                        get_task(task_name),
                        human,
                        assistant,
                        SafetyFilter(),
                        rng=_rng(run_seed, index, p, k),
                        interface=interface,
                    )
                    wall = time.perf_counter() - t0
                    interaction = result.interaction()
                    success, duration = result.success, result.duration_s
                    row = {
                        **result.trial_row(k, reference),
                        "duration_s": duration,
                        "phase": phase.name,
                        "condition": condition,
                        "repetition": repetition,
                        "model_round": -1 if model is None or model.round is None else model.round,
                        **result.metrics(reference),
                        "wall_duration_s": wall,
                    }
                    frame = result.step_frame()
                    frame.insert(0, "trial", k)
                    sink.record_trial(participant, trial_id, seed, frame, row)
                history.append((phase.name, task_name, interaction))
                counts[condition, task_name] = counts.get((condition, task_name), 0) + 1
                if condition == "noassist" and success:
                    references.setdefault(task_name, []).append(duration)
    survey = protocol.survey
    if survey is not None and survey.synthetic and not recorded.surveyed:
        rng = _rng(run_seed, index, _SURVEY_TAG)
        rows = [
            {
                "scale": scale,
                "item": f"{scale}_{i + 1}",
                "value": float(rng.integers(survey.low, survey.high + 1)),
                "synthetic": True,
            }
            for scale, n in survey.scales.items()
            for i in range(n)
        ]
        sink.record_survey(participant, pd.DataFrame(rows))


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
) -> None:
    """Run simulated participant ``index`` through every phase, recording into ``store``.

    Trials already journaled in ``store`` are not run again (see the module docstring).

    Args:
        protocol: The protocol.
        index: 0-based participant index (pseudonym ``protocol.participants.ids()[index]``).
        store: The open run store.
        run_seed: The run seed.
        train: Learner config overrides, ``{"sari": {...SariConfig fields},
            "dagger": {...DaggerConfig fields}}`` (e.g. fewer steps for tests).
    """
    participant = protocol.participants.ids()[index]
    _session(
        protocol, index, run_seed, _StoreSink(store), _recorded(store, participant), train or {}
    )


def _worker(
    args: tuple[dict[str, Any], int, int, _Recorded, dict[str, Any]],
) -> tuple[list[tuple[Any, ...]], str | None]:
    import torch

    torch.set_num_threads(1)
    data, index, run_seed, recorded, train = args
    collector = _Collector()
    try:
        _session(parse_protocol(data), index, run_seed, collector, recorded, train)
    except Exception:
        return collector.ops, traceback.format_exc()
    return collector.ops, None


class RunFailed(StudyError):
    """Some participants of a run raised; the others were recorded."""


def _run_all(store: RunStore, protocol: Protocol, workers: int) -> Path:
    run_seed = int(store.meta["seed"])
    train: dict[str, Any] = dict(store.meta.get("train") or {})
    count = int(store.meta.get("participants", protocol.participants.count))
    failures: list[str] = []
    ids = protocol.participants.ids()
    if workers <= 1:
        for index in range(count):
            try:
                run_participant(protocol, index, store, run_seed, train=train)
            except Exception:
                failures.append(f"participant {ids[index]}:\n{traceback.format_exc()}")
    else:
        data = protocol.model_dump(mode="json")
        jobs = [(data, i, run_seed, _recorded(store, ids[i]), train) for i in range(count)]
        ctx = multiprocessing.get_context("spawn")
        with ctx.Pool(workers) as pool:
            for index, (ops, error) in enumerate(pool.imap(_worker, jobs)):
                _replay(store, ops)
                if error is not None:
                    failures.append(f"participant {ids[index]}:\n{error}")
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
    train: Mapping[str, Any] | None = None,
) -> Path:
    """Run a protocol's simulated participants into a new run folder ``out``.

    Args:
        protocol_path: A protocol file (or a loaded :class:`Protocol`).
        out: The run folder (must not hold a run yet).
        participants: Run this many participants (default: the protocol's count).
        workers: Processes (1: in this process).
        seed: Run seed (default: the protocol's seed).
        train: Learner config overrides (see :func:`run_participant`).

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
    store = RunStore.create(out, meta, protocol_sha256(protocol))
    return _run_all(store, protocol, workers)


def resume(folder: str | Path, workers: int = 1) -> Path:
    """Continue the stopped run in ``folder`` with its recorded protocol and seed."""
    store = RunStore.open(folder)
    protocol = parse_protocol(store.meta["protocol"], str(Path(folder) / "meta.json"))
    store = RunStore.open(folder, expected_sha=protocol_sha256(protocol))
    return _run_all(store, protocol, workers)
