"""The protocol's models: a whole study, its phases and its survey (the YAML schema).

A protocol names the study and its version, the scene layout, the
teleoperation interface, the participants (simulated, with every parameter of
:class:`~study.people.config.SimulatedConfig`, or real, at a device), the
phases run in order, and the survey at the end.
:func:`~study.protocol.load_protocol` checks a file completely before anything
runs; every error is one line naming the file, the key path, the reason and
the valid choices, e.g.
``protocols/x.yaml: phases[1].tasks[0]: unknown task 'cupp' (known: notepad, ...)``.

What a phase means for the runner:

- Trials: for every condition, in the participant's condition order
  (:func:`~study.protocol.condition_order`: a balanced Latin square over
  participants when counterbalanced, else as listed), every task ``trials_per_task`` times,
  arranged by ``order`` (:func:`~study.protocol.trial_schedule`).
- Models: a condition that needs a learned model (``sari``, ``sari_task``,
  ``sari_all``, ``dagger``, ``dropout``) is fit just before its first trial of
  the phase on the interactions recorded so far that its data scope allows,
  and refit after every ``retrain_every`` trials it runs of a task (0: not
  refit during the phase).
  ``sari``, ``dagger`` and ``dropout`` learn from the phase's ``data_scope``:
  ``all`` (everything this participant recorded so far), ``task`` (only the
  task about to be run), ``phase`` (only this phase's trials). ``sari_task``
  always uses ``task`` (the paper's "Ours (task)"), ``sari_all`` always
  ``all`` ("Ours (all)").
- ``assistants`` (protocol level) defines further conditions by kind and
  config overrides (:mod:`study.protocol.assistants`); a variant is treated as
  its kind everywhere here (a ``sari`` variant needs a model, its scope is its
  ``scope`` or the phase's ``data_scope``, a ``bayes`` one needs ``known_goals``).
- Data before the first trial (checked on load): a model condition is refused
  unless, for every task of the phase, some interaction in its scope can exist
  before its first trial of that task, i.e. at least one of: ``retrain_every``
  > 0 (the first trials run untrained and teach it); the phase is not
  counterbalanced and another condition (typically ``noassist``) is listed
  before it, so its trials of every task of the phase run first; an earlier
  phase has trials in scope (scope ``all``: any earlier phase; scope ``task``:
  an earlier phase with that task; scope ``phase``: none).
- ``share_data: false``: of this phase's trials a model learns only from its
  own condition's (earlier phases as its scope allows), so learned variants
  run in one phase all meet its tasks with the same data (an ablation).
- ``requires`` names phases that must have run for this participant first;
  each must exist and come earlier in the list.
- ``kind: practice`` marks a phase of practice trials (getting used to the
  controls): they run and are recorded like any other, every trial row of a
  run with a practice phase carries ``practice`` (True for these), the analysis
  leaves them out by default (:attr:`analysis.load.Run.trials`), and no model
  learns from them. Another phase may not ``require`` a practice phase.
- ``display`` (protocol level) is what a real participant's window shows
  beyond the defaults: ``show_beta`` draws how much the robot helps as a bar.
- ``bayes`` knows the goal set ``known_goals`` (goal tasks only), which must
  not be empty when it is a condition.

The models are frozen and strict, and refuse unknown keys; :mod:`study.protocol.loader`
turns a validation failure into one :class:`~study.protocol.ProtocolError` line.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field, PrivateAttr, ValidationInfo, field_validator, model_validator

from analysis.plan import AnalysisPlan, default_plan, plan_from_mapping
from analysis.schema import MODEL_CONDITIONS
from robot.layout import SceneConfig
from study.errors import UsageError
from study.protocol.analysis_section import check_against_phases, check_section
from study.protocol.assistants import (
    BUILTIN,
    AssistantVariant,
    check_phase_conditions,
    check_variant_names,
)
from study.protocol.base import StrictModel, first_duplicate
from study.protocol.errors import Problem
from study.protocol.names import GoalName, Name, OrderName, PhaseKind, ScopeName, TaskName
from study.protocol.participants import InterfaceSpec, Participants
from study.protocol.plausible import check_plausible
from study.protocol.responder import EXPERIENCE_SCALES, Responder
from study.protocol.scene import resolve_scene

SOURCE = "source"
"""Key of the validation context that names where the protocol came from (a file path)."""


class Phase(StrictModel):
    """One part of the study (see the module docstring for what the runner does with it).

    Attributes:
        name: Unique phase name.
        tasks: Tasks of the phase.
        conditions: Conditions compared (each runs every task): built-in ones or the
            protocol's ``assistants``.
        trials_per_task: Trials of each task under each condition.
        order: ``blocked`` (all of task A, then task B), ``alternating``
            (A B A B) or ``random`` (a seeded permutation).
        retrain_every: Refit the models after this many trials of a task (0: never).
        data_scope: Interactions ``sari``, ``dagger`` and ``dropout`` learn from:
            ``all``, ``task`` or ``phase``.
        requires: Phases that must have run before (each earlier in the list).
        known_goals: The goal set ``bayes`` knows (goal tasks only).
        counterbalance: Overrides the protocol's ``counterbalance``.
        kind: ``study`` or ``practice`` (see the module docstring).
        share_data: False: of this phase's trials a model learns from its own
            condition's only (see the module docstring).
    """

    name: Name
    tasks: list[TaskName] = Field(min_length=1)
    conditions: list[Name] = Field(min_length=1)
    trials_per_task: int = Field(ge=1)
    order: OrderName = "blocked"
    retrain_every: int = Field(default=0, ge=0)
    data_scope: ScopeName = "all"
    requires: list[str] = []
    known_goals: list[GoalName] = []
    counterbalance: bool | None = None
    kind: PhaseKind = "study"
    share_data: bool = True

    omitted_when_default = ("share_data",)
    bounds_prefix = "phases[]."

    @property
    def practice(self) -> bool:
        """Whether this is a practice phase."""
        return self.kind == "practice"

    @model_validator(mode="after")
    def _consistent(self) -> Phase:
        for key in ("tasks", "conditions", "known_goals"):
            values = getattr(self, key)
            dup = first_duplicate(values)
            if dup is not None:
                raise Problem(f"{values[dup]!r} is listed twice", key, dup)
        if self.retrain_every > self.trials_per_task:
            raise Problem(
                f"retrains every {self.retrain_every} trials, but there are only "
                f"{self.trials_per_task} trials per task (use 0..{self.trials_per_task})",
                "retrain_every",
            )
        return self

    @property
    def trials(self) -> int:
        """Trials of this phase for one participant."""
        return len(self.tasks) * self.trials_per_task * len(self.conditions)

    def scope_of(self, condition: str) -> str | None:
        """Data scope a built-in condition's model learns from (None: it needs no model).

        A protocol's variants have theirs: :meth:`Protocol.scope_of`.
        """
        if condition not in MODEL_CONDITIONS:
            return None
        return {"sari_task": "task", "sari_all": "all"}.get(condition, self.data_scope)


class Survey(StrictModel):
    """The Likert survey after the last phase.

    Attributes:
        scales: Items per scale (the paper's: recognize, replicate, return,
            improve, prefer).
        low: Lowest answer.
        high: Highest answer.
        synthetic: Simulated participants answer with a synthetic responder
            (answers flagged synthetic); without it they skip the survey.
        responder: How the synthetic responder answers (:mod:`study.trial.survey`).
    """

    scales: dict[Name, Annotated[int, Field(ge=1)]] = Field(min_length=1)
    low: int = 1
    high: int = 7
    synthetic: bool = False
    responder: Responder = Responder()

    bounds_prefix = "survey."

    @model_validator(mode="after")
    def _range(self) -> Survey:
        if self.low >= self.high:
            raise Problem(f"must be greater than low ({self.low}), got {self.high}", "high")
        if self.responder.model == "experience":
            for scale in self.scales:
                if scale not in EXPERIENCE_SCALES:
                    raise Problem(
                        f"the experience responder has no model of scale {scale!r} "
                        f"(known: {', '.join(EXPERIENCE_SCALES)}; or responder model: uniform)",
                        "scales",
                        scale,
                    )
        return self

    @property
    def items(self) -> int:
        """Number of questions."""
        return sum(self.scales.values())


class Display(StrictModel):
    """What a real participant's window shows beyond the task, the time and the keys.

    Attributes:
        show_beta: Show how much the robot is helping (beta) as a bar: a
            study-design choice (the participant may then notice the assistance).
    """

    show_beta: bool = False


class Protocol(StrictModel):
    """A whole study protocol.

    Attributes:
        study: Study id (also used in run folder names).
        version: Protocol version, a string (quote numbers in YAML).
        seed: Run seed from which every participant's seeds are derived.
        scene: Scene config keys (:meth:`SceneConfig.from_mapping`); holds the
            full resolved layout once validated.
        interface: The teleoperation interface.
        participants: Who takes part.
        phases: Phases, run in this order.
        counterbalance: Counterbalance condition order over participants
            (balanced Latin square), unless a phase says otherwise.
        survey: The survey at the end, if any.
        display: What a real participant's window shows.
        assistants: Conditions defined by kind and config overrides
            (:mod:`study.protocol.assistants`), listed in phases like built-in ones.
        analysis: The registered analysis plan (:mod:`study.protocol.analysis_section`),
            written out in full; None in a protocol without one (its runs are analysed
            with :func:`analysis.plan.default_plan`).
    """

    study: Name
    version: str = Field(min_length=1)
    seed: int = Field(default=0, ge=0)
    scene: dict[str, Any] = Field(default_factory=dict, validate_default=True)
    interface: InterfaceSpec = InterfaceSpec()
    participants: Participants
    phases: list[Phase] = Field(min_length=1)
    counterbalance: bool = True
    survey: Survey | None = None
    display: Display = Display()
    assistants: dict[Name, AssistantVariant] = Field(default_factory=dict)
    analysis: dict[str, Any] | None = None

    _source: str = PrivateAttr(default="<dict>")
    omitted_when_default = ("assistants",)
    bounds_prefix = ""

    @field_validator("scene")
    @classmethod
    def _resolve(cls, value: dict[str, Any]) -> dict[str, Any]:
        return resolve_scene(value)

    @field_validator("assistants")
    @classmethod
    def _new_names(cls, value: dict[str, AssistantVariant]) -> dict[str, AssistantVariant]:
        check_variant_names(value)
        return value

    @field_validator("analysis")
    @classmethod
    def _check_analysis(cls, value: dict[str, Any] | None) -> dict[str, Any] | None:
        return None if value is None else check_section(value)

    @model_validator(mode="after")
    def _remember_source(self, info: ValidationInfo) -> Protocol:
        """Keep the source named by the validation context (see :data:`SOURCE`)."""
        if info.context and SOURCE in info.context:
            self._source = str(info.context[SOURCE])
        return self

    @model_validator(mode="after")
    def _consistent(self) -> Protocol:
        check_plausible(self)  # every number finite and inside its bounds (bounds.py)
        check_phase_conditions(self.phases, self.assistants)
        index: dict[str, int] = {}
        for i, phase in enumerate(self.phases):
            if phase.name in index:
                raise Problem(f"duplicate phase name {phase.name!r}", "phases", i, "name")
            index[phase.name] = i
        for i, phase in enumerate(self.phases):
            for j, required in enumerate(phase.requires):
                where = ("phases", i, "requires", j)
                if required not in index:
                    raise Problem(
                        f"unknown phase {required!r} (phases: {', '.join(index)})", *where
                    )
                if self.phases[index[required]].practice:
                    raise Problem(
                        f"phase {required!r} is a practice phase: practice trials are not "
                        "data, so no phase can require them",
                        *where,
                    )
                if index[required] >= i:
                    raise Problem(
                        f"phase {required!r} does not run before {phase.name!r}: "
                        f"a required phase must come earlier in the list",
                        *where,
                    )
            self._check_data(i)
        if self.analysis is not None:
            check_against_phases(self.plan, self.phases)
        if self.survey is not None and self.survey.synthetic and self.participants.real is not None:
            raise Problem(
                "a synthetic responder needs simulated participants", "survey", "synthetic"
            )
        return self

    def _check_data(self, i: int) -> None:
        """Refuse a model condition that could run before any data in its scope exists."""
        phase = self.phases[i]
        earlier = [q for q in self.phases[:i] if not q.practice]  # no model learns from those
        if phase.retrain_every > 0:
            return
        for j, condition in enumerate(phase.conditions):
            scope = self.scope_of(phase, condition)
            if scope is None:
                continue
            if j > 0 and not self.counterbalanced(phase) and phase.share_data:
                continue  # the conditions listed before it run first, on every task
            for task in phase.tasks:
                if scope == "all" and earlier:
                    continue
                if scope == "task" and any(task in q.tasks for q in earlier):
                    continue
                raise Problem(
                    f"{condition!r} needs a learned model, but no interactions in its data "
                    f"scope ({scope}) exist before its first {task!r} trial: add an earlier "
                    f"phase with such trials, list 'noassist' before it and set "
                    f"counterbalance: false, or set retrain_every > 0",
                    "phases",
                    i,
                    "conditions",
                    j,
                )

    @property
    def plan(self) -> AnalysisPlan:
        """The analysis plan (the default plan when the protocol registers none)."""
        if self.analysis is None:
            return default_plan()
        return plan_from_mapping(self.analysis, source=self.source)

    def variant(self, condition: str) -> AssistantVariant:
        """The assistant of ``condition``: a variant of ``assistants`` or a built-in one."""
        return self.assistants.get(condition) or BUILTIN[condition]

    def scope_of(self, phase: Phase, condition: str) -> str | None:
        """Data scope ``condition``'s model learns from in ``phase`` (None: it needs no model)."""
        variant = self.variant(condition)
        if not variant.learns:
            return None
        return variant.scope or phase.data_scope

    @property
    def source(self) -> str:
        """Where the protocol came from (a file path, or ``<dict>``)."""
        return self._source

    def phase(self, name: str) -> Phase:
        """The phase called ``name``.

        Raises:
            UsageError: For an unknown name, listing the phases.
        """
        for phase in self.phases:
            if phase.name == name:
                return phase
        names = ", ".join(p.name for p in self.phases)
        raise UsageError(f"unknown phase {name!r} (phases: {names})")

    def counterbalanced(self, phase: Phase) -> bool:
        """Whether ``phase``'s condition order is counterbalanced over participants."""
        return self.counterbalance if phase.counterbalance is None else phase.counterbalance

    @property
    def has_practice(self) -> bool:
        """Whether any phase is a practice phase (its trial rows then carry ``practice``)."""
        return any(phase.practice for phase in self.phases)

    @property
    def trials_per_participant(self) -> int:
        """Trials one participant runs over all phases."""
        return sum(phase.trials for phase in self.phases)

    def scene_config(self) -> SceneConfig:
        """The scene config (geometry is checked when the scene loads)."""
        return SceneConfig.from_mapping(self.scene)
