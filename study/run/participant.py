"""One participant's session: every phase of the protocol, trial by trial, into a sink.

:class:`ParticipantSession` runs the protocol's phases in order. For each
scheduled trial it either replays what the store already recorded (a resume:
the interaction is rebuilt from the steps, the participant's trust from the
outcome and beta) or asks the hooks and runs it; before a trial it (re)trains
the phase's model when the protocol's cadence says so. Training data are the
last attempt of every trial that ran, in the order they ran, filtered by the
condition's data scope (all, the task's, or the phase's; in a phase with
``share_data: false`` only the condition's own trials of the phase); practice trials
(a ``kind: practice`` phase) are never training data.

Every session runs its linear algebra on one thread (:func:`single_threaded`):
floating-point results of a product depend on how many threads split it, and
this is what makes a session give the same numbers in this process, a spawned
worker or a Ray task.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from assist.bayes import Bayes
from assist.data import Interaction
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.errors import UsageError
from study.people.simulated import SimulatedParticipant
from study.protocol import Phase, Protocol, condition_order, trial_schedule
from study.run.learners import Model, assistant_for, new_learner
from study.run.messages import Sink
from study.run.seeds import MODEL_TAG, PARTICIPANT_TAG, SURVEY_TAG, rng_of, seed_of, trial_id
from study.run.session_hooks import (
    SessionHooks,
    SessionStopped,
    TrialInfo,
    check_phases,
    check_started,
    wanted_phases,
)
from study.run.stored_trials import Recorded, interaction_from_record
from study.trial.loop import TrialResult, run_trial
from study.trial.survey import experience_row, recorded_metrics, synthetic_answers
from study.trial.tasks import get_task
from study.trial.teleop import Participant

_ASSISTED_BETA = 0.05
"""Mean beta above which a trial counts as assisted for the participant's trust."""


@contextmanager
def single_threaded() -> Iterator[None]:
    """One BLAS/OpenMP thread and one torch thread for the session, restored after."""
    import torch
    from threadpoolctl import threadpool_limits

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        torch.set_num_threads(before)


@dataclass
class _PhaseState:
    """The models of one phase and what they have seen."""

    models: dict[tuple[str, str], Model] = field(default_factory=dict)
    counts: dict[tuple[str, str], int] = field(default_factory=dict)
    bayes: dict[str, Bayes] = field(default_factory=dict)  # by condition


class ParticipantSession:
    """Participant ``index`` of a run through the protocol's phases, into ``sink``.

    Args:
        protocol: The protocol.
        index: 0-based participant index (seeds, Latin-square row, simulated pseudonym).
        run_seed: The run seed.
        sink: Where the records go.
        recorded: What the run folder already holds of this participant.
        train: Learner config overrides (see :func:`study.run.learners.new_learner`).
        phases: Run only these phases (default: all). A phase left out still
            contributes its recorded trials to the training data of later phases.
        participant: Pseudonym of a given ``human`` (a real participant).
        human: A participant to run instead of the protocol's simulated one.
        hooks: How trials are started, redone or stopped.
    """

    def __init__(
        self,
        protocol: Protocol,
        index: int,
        run_seed: int,
        sink: Sink,
        recorded: Recorded,
        train: Mapping[str, Any],
        *,
        phases: Sequence[str] | None = None,
        participant: str | None = None,
        human: Participant | None = None,
        hooks: SessionHooks | None = None,
    ) -> None:
        self.protocol = protocol
        self.index = index
        self.run_seed = run_seed
        self.sink = sink
        self.recorded = recorded
        self.train = train
        self.wanted = wanted_phases(protocol, phases)
        self.participant = participant
        self.human = human
        self.hooks = hooks or SessionHooks()
        # (phase, condition, task, interaction) of every trial that ran, in order
        self.history: list[tuple[str, str, str, Interaction]] = []
        self.ran: set[str] = set()  # phases with a trial that ran (not skipped)
        self.started: set[str] = set()
        self.next_round = 0
        self.experienced: dict[tuple[int, int], dict[str, Any]] = {}  # (phase, trial) -> last

    def run(self) -> None:
        """Run the session.

        Raises:
            PhaseOrderError: If a phase would start before a phase it requires ran.
            SessionStopped: If the hooks stopped the session.
        """
        if self.participant is None and self.protocol.participants.simulated is not None:
            who = self.protocol.participants.ids()[self.index]
        else:
            who = self.participant or "the participant"
        check_phases(self.protocol, who, self.wanted, self.recorded.phases)
        # a window or a paced display shows the arm; a batch run draws nothing, so it loads no
        # visual meshes (the physics is the same bit for bit)
        shown = self.hooks.gui or self.hooks.paced
        config = self.protocol.scene_config()
        with single_threaded(), Scene(config, gui=self.hooks.gui, visuals=shown) as scene:
            human, pseudonym = self._who(scene)
            for p, phase in enumerate(self.protocol.phases):
                self._phase(scene, human, pseudonym, p, phase)
            self._survey(pseudonym)

    def _who(self, scene: Scene) -> tuple[Participant, str]:
        human = self.hooks.participant(scene) or self.human
        participant = self.participant
        if human is None:
            spec = self.protocol.participants.simulated
            if spec is None:
                raise UsageError("the runner runs simulated participants only (use `sari session`)")
            participant = self.protocol.participants.ids()[self.index]
            human = SimulatedParticipant(
                spec.config(
                    seed=seed_of(self.run_seed, self.index, PARTICIPANT_TAG), index=self.index
                ),
                self.protocol.interface.config(),
            )
        if participant is None:
            raise UsageError("a session with a given participant needs its pseudonym")
        return human, participant

    def _phase(
        self, scene: Scene, human: Participant, participant: str, p: int, phase: Phase
    ) -> None:
        active = phase.name in self.wanted
        order = condition_order(phase, self.index, self.protocol.counterbalanced(phase))
        schedule = trial_schedule(phase, order, rng_of(self.run_seed, self.index, p))
        state = _PhaseState()
        for k, (condition, task_name, repetition) in enumerate(schedule):
            if not active and trial_id(phase.name, k, 0) not in self.recorded.rows:
                continue
            model = self._model(phase, state, condition, task_name, participant)
            info = TrialInfo(
                participant,
                phase.name,
                trial_id(phase.name, k, 0),
                k,
                len(schedule),
                task_name,
                condition,
                repetition,
                0,
            )
            last = self._attempts(scene, human, p, phase, state, model, info)
            if last is None:
                continue  # skipped: no data, no count
            self.ran.add(phase.name)
            if not phase.practice:  # practice trials are not training data
                self.history.append((phase.name, condition, task_name, last))
            state.counts[condition, task_name] = state.counts.get((condition, task_name), 0) + 1

    def _model(
        self, phase: Phase, state: _PhaseState, condition: str, task: str, participant: str
    ) -> Model | None:
        """The phase's model for this trial, (re)trained first when the cadence says so."""
        scope = self.protocol.scope_of(phase, condition)
        if scope is None:
            return None
        key = (condition, task if scope == "task" else "")
        model = state.models.get(key)
        n_run = state.counts.get((condition, task), 0)
        due = model is None or (
            phase.retrain_every > 0 and n_run > 0 and n_run % phase.retrain_every == 0
        )
        if not due:
            return model
        data = [
            inter
            for ph, cond, tk, inter in self.history
            if (phase.share_data or ph != phase.name or cond == condition)
            and (
                scope == "all"
                or (scope == "task" and tk == task)
                or (scope == "phase" and ph == phase.name)
            )
        ]
        if model is None:
            model = Model(new_learner(self.protocol.variant(condition), 0, self.train))
            state.models[key] = model
        if data:
            round_ = self.next_round
            self.next_round += 1
            model.next_round(round_, data, seed_of(self.run_seed, self.index, MODEL_TAG, round_))
            if round_ not in self.recorded.models:
                model.fit(self.protocol.variant(condition), self.train)
                self.sink.save_model(participant, round_, model.assistant)
        return model

    def _attempts(
        self,
        scene: Scene,
        human: Participant,
        p: int,
        phase: Phase,
        state: _PhaseState,
        model: Model | None,
        first: TrialInfo,
    ) -> Interaction | None:
        """Every attempt of one scheduled trial; the interaction of the last that ran counts."""
        last: Interaction | None = None
        attempt = 0
        while True:
            tid = trial_id(phase.name, first.index, attempt)
            extra = (attempt,) if attempt else ()
            seed = seed_of(self.run_seed, self.index, p, first.index, *extra)
            if tid in self.recorded.rows:
                replayed = self._replayed(human, tid, p)
                if replayed is not None:
                    last = replayed
                attempt += 1
                if trial_id(phase.name, first.index, attempt) in self.recorded.rows:
                    continue
                return last  # a trial recorded on another day stands as it is
            if phase.name not in self.started:
                check_started(phase, first.participant, self.ran)
                self.started.add(phase.name)
            info = replace(first, trial_id=tid, attempt=attempt)
            decision = self.hooks.before(info)
            if decision == "stop":
                raise SessionStopped(
                    f"session of {info.participant} stopped before {tid}; what ran "
                    "is recorded and the session can be resumed"
                )
            if decision == "skip":
                row = {**_skipped(info), **self._practice(phase)}
                self.sink.record_trial(info.participant, tid, seed, pd.DataFrame(), row)
                return last
            variant = self.protocol.variant(info.condition)
            bayes = state.bayes.get(info.condition)
            assistant = assistant_for(model, variant, scene, phase, bayes, self.train)
            if isinstance(assistant, Bayes):
                state.bayes[info.condition] = assistant
            t0 = time.perf_counter()
            result: TrialResult = run_trial(
                scene,
                get_task(info.task),
                human,
                assistant,
                SafetyFilter(),
                rng=rng_of(self.run_seed, self.index, p, first.index, *extra),
                interface=self.protocol.interface.config(),
                paced=self.hooks.paced,
                display=self.hooks.display(info, phase) if self.hooks.paced else None,
            )
            row = {
                **result.trial_row(first.index),
                "phase": phase.name,
                "condition": info.condition,
                "repetition": info.repetition,
                "attempt": attempt,
                "model_round": -1 if model is None or model.round is None else model.round,
                "wall_duration_s": time.perf_counter() - t0,
                **self._practice(phase),
            }
            self.sink.record_trial(
                info.participant, tid, seed, result.step_frame(trial=first.index), row
            )
            metrics = result.metrics()  # the trial's measures, for the hooks' summary too
            if self._reads_experience:
                self._experience(p, row, metrics)
            last = result.interaction()
            if not self.hooks.after(info, {**metrics, **row}):
                return last
            attempt += 1

    def _practice(self, phase: Phase) -> dict[str, bool]:
        """The ``practice`` column, in runs whose protocol has a practice phase only."""
        return {"practice": phase.practice} if self.protocol.has_practice else {}

    @property
    def _reads_experience(self) -> bool:
        survey = self.protocol.survey
        return survey is not None and survey.synthetic and survey.responder.model == "experience"

    def _experience(self, p: int, row: dict[str, Any], metrics: dict[str, Any]) -> None:
        """Remember what a trial was like for the survey (a redo replaces its trial)."""
        round_ = int(row.get("model_round", -1))
        self.experienced[p, int(row["trial"])] = experience_row(p, row, metrics, round_)

    def _replayed(self, human: Participant, tid: str, p: int) -> Interaction | None:
        """A recorded attempt as it ran (None: it was skipped)."""
        row = self.recorded.rows[tid]
        if row.get("outcome") == "skipped":
            return None
        steps = self.recorded.steps.get(tid, pd.DataFrame())
        if self._reads_experience and len(steps):
            self._experience(p, row, recorded_metrics(row, steps))
        beta = float(np.mean(steps["beta"])) if len(steps) else 0.0
        human.end_trial(bool(row["success"]), assisted=beta > _ASSISTED_BETA, task=str(row["task"]))
        return interaction_from_record(row, steps)

    def _survey(self, participant: str) -> None:
        survey = self.protocol.survey
        if (
            survey is None
            or self.recorded.surveyed
            or self.protocol.phases[-1].name not in self.wanted
        ):
            return
        if survey.synthetic:
            answers: pd.DataFrame | None = synthetic_answers(
                survey.scales,
                survey.low,
                survey.high,
                survey.responder.config(),
                list(self.experienced.values()),
                rng_of(self.run_seed, self.index, SURVEY_TAG),
            )
        else:
            answers = self.hooks.survey(participant, survey)
        if answers is not None:
            self.sink.record_survey(participant, answers)


def _skipped(info: TrialInfo) -> dict[str, Any]:
    """The row of a skipped trial: where it stood in the protocol, nothing measured."""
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
