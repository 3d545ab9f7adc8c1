"""Study protocols: the YAML files that say who does which trials, in what order.

A protocol names the study and its version, the scene layout, the
teleoperation interface, the participants (simulated, with every parameter of
:class:`~study.trial.participants.SimulatedConfig`, or real, at a device), the
phases run in order, and the survey at the end. :func:`load_protocol` checks a
file completely before anything runs; every error is one line naming the file,
the key path, the reason and the valid choices, e.g.
``protocols/x.yaml: phases[1].tasks[0]: unknown task 'cupp' (known: notepad, ...)``.

What a phase means for the runner:

- Trials: for every condition, in the participant's condition order
  (:func:`condition_order`: a balanced Latin square over participants when
  counterbalanced, else as listed), every task ``trials_per_task`` times,
  arranged by ``order`` (:func:`trial_schedule`).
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
- Data before the first trial (checked on load): a model condition is refused
  unless, for every task of the phase, some interaction in its scope can exist
  before its first trial of that task, i.e. at least one of: ``retrain_every``
  > 0 (the first trials run untrained and teach it); the phase is not
  counterbalanced and another condition (typically ``noassist``) is listed
  before it, so its trials of every task of the phase run first; an earlier
  phase has trials in scope (scope ``all``: any earlier phase; scope ``task``:
  an earlier phase with that task; scope ``phase``: none).
- ``requires`` names phases that must have run for this participant first;
  each must exist and come earlier in the list.
- ``bayes`` knows the goal set ``known_goals`` (goal tasks only), which must
  not be empty when it is a condition.

Simulated participants: ``style`` is the style for tasks not in ``styles``.
With ``style_pool``, each participant's default style is instead drawn from
the pool as ``pool[np.random.default_rng(seed).integers(len(pool))]`` with
that participant's seed (:meth:`SimulatedSpec.config`); ``styles`` still wins
per task. With ``survey.synthetic``, simulated participants answer the survey
through a synthetic responder whose answers are flagged synthetic.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, fields
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from robot.errors import SceneConfigError
from robot.scene import OBJECTS, Placement, SceneConfig
from study.errors import StudyError, UsageError
from study.trial.participants import STYLES, SimulatedConfig
from study.trial.tasks import TASKS
from study.trial.teleop import InterfaceConfig

CONDITIONS: Mapping[str, str] = {
    "noassist": "the human alone (beta = 0)",
    "bayes": "policy blending over the known goal set (Dragan & Srinivasa 2013)",
    "sari": "the learned assistant, trained on the phase's data scope",
    "sari_task": "the learned assistant trained on this task's data only (Ours (task))",
    "sari_all": "the learned assistant trained on all data (Ours (all))",
    "dagger": "behaviour cloning from the history, aggregated data",
    "dropout": "DropoutDAgger: MC-dropout variance sets beta",
}
"""Every condition by name, with what it is."""

MODEL_CONDITIONS = ("sari", "sari_task", "sari_all", "dagger", "dropout")
"""Conditions that need a model trained on recorded interactions."""

ORDERS = ("blocked", "alternating", "random")
DATA_SCOPES = ("all", "task", "phase")
INPUTS = ("joystick", "keyboard")
GOAL_TASKS = tuple(name for name, task in TASKS.items() if task.kind == "goal")
PAPER_SCALES = ("recognize", "replicate", "return", "improve", "prefer")
"""The survey scales of the paper's user study."""

_SIM = SimulatedConfig()
_PLACEMENT_KEYS = tuple(f.name for f in fields(Placement))


class ProtocolError(StudyError):
    """A protocol file or mapping is invalid.

    Attributes:
        source: The file (or ``<dict>``) the protocol came from.
        path: Key path of the offending value, e.g. ``phases[1].tasks[0]``.
        reason: What is wrong, with the valid choices where there are any.
    """

    def __init__(self, reason: str, *, source: str = "", path: str = "") -> None:
        super().__init__(": ".join(part for part in (source, path, reason) if part))
        self.source, self.path, self.reason = source, path, reason


class _Problem(ValueError):
    """A validation failure at ``path`` below the value being validated."""

    def __init__(self, reason: str, *path: str | int) -> None:
        super().__init__(f"{_format_path(path)}: {reason}" if path else reason)
        self.reason, self.path = reason, path


def _format_path(loc: Sequence[str | int]) -> str:
    out = ""
    for part in loc:
        if part == "[key]":
            continue
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _one_of(kind: str, choices: Sequence[str]) -> AfterValidator:
    def check(value: str) -> str:
        if value not in choices:
            raise _Problem(f"unknown {kind} {value!r} (known: {', '.join(choices)})")
        return value

    return AfterValidator(check)


def _goal(value: str) -> str:
    if value not in GOAL_TASKS:
        raise _Problem(f"{value!r} is a skill, not a goal (goals: {', '.join(GOAL_TASKS)})")
    return value


TaskName = Annotated[str, _one_of("task", tuple(TASKS))]
GoalName = Annotated[str, _one_of("task", tuple(TASKS)), AfterValidator(_goal)]
ConditionName = Annotated[str, _one_of("condition", tuple(CONDITIONS))]
StyleName = Annotated[str, _one_of("style", STYLES)]
OrderName = Annotated[str, _one_of("order", ORDERS)]
ScopeName = Annotated[str, _one_of("data scope", DATA_SCOPES)]
InputName = Annotated[str, _one_of("input", INPUTS)]
Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")]


_PSEUDONYM = re.compile(r"^[A-Z]{1,3}[0-9]{2,4}$")


def _pseudonym(value: str) -> str:
    if not _PSEUDONYM.match(value):
        raise _Problem(f"{value!r} is not a pseudonym (expected a code like P07, never a name)")
    return value


Pseudonym = Annotated[str, AfterValidator(_pseudonym)]


def _duplicate(values: Sequence[Any]) -> int | None:
    """Index of the first value seen before, if any."""
    seen: set[Any] = set()
    for i, value in enumerate(values):
        if value in seen:
            return i
        seen.add(value)
    return None


class _Model(BaseModel):
    """Frozen, strict, and unknown keys are named with the known ones."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    @model_validator(mode="before")
    @classmethod
    def _known_keys_only(cls, data: Any) -> Any:
        if isinstance(data, Mapping):
            for key in data:
                if key not in cls.model_fields:
                    raise _Problem(f"unknown key {key!r} (known: {', '.join(cls.model_fields)})")
        return data


class InterfaceSpec(_Model):
    """The teleoperation interface (see :class:`~study.trial.teleop.InterfaceConfig`).

    Attributes:
        max_speed: End-effector speed at full joystick deflection [m/s].
    """

    max_speed: float = Field(default=InterfaceConfig().max_speed, gt=0)

    def config(self) -> InterfaceConfig:
        """The interface config the trial loop uses."""
        return InterfaceConfig(max_speed=self.max_speed)


class SimulatedSpec(_Model):
    """Simulated participants; the fields after ``style_pool`` are :class:`SimulatedConfig`'s.

    Attributes:
        count: Number of participants.
        style: Style for tasks not listed in ``styles`` (unless drawn from ``style_pool``).
        styles: Style per task.
        style_pool: Styles from which each participant's default style is drawn.
        sigma: Joystick noise per axis [full deflection].
        deadband: Radial deadband [full deflection].
        delay: Reaction delay [s].
        speed: Cruise deflection in (0, 1].
        gain: Approach gain [1/s].
        agree_cos: Smallest cosine of robot vs. wanted motion that counts as agreeing.
        agree_speed: Smallest share of the wanted speed that counts as progress.
        probe_after: Time pushing before letting go to watch the robot [s].
        probe_backoff: Factor on ``probe_after`` after a probe that found no help.
        probe_max: Longest time between probes [s].
        patience: Time the robot may disagree before the participant pushes again [s].
        arc_rise: ``arc`` style: via-point height above the path's higher end [m].
        cautious_speed: ``cautious`` style: factor on the cruise speed.
        cautious_height: ``cautious`` style: height where the descent starts [m].
        trust_rate: Co-adaptation: share of the remaining trust gained per assisted success.
        trust_max: Largest trust, in [0, 1).
        impatience: Slow help is accepted while progress keeps up with this many
            times the participant's own time; 0: accepted until the timeout.
    """

    count: int = Field(ge=1)
    style: StyleName = _SIM.style
    styles: dict[TaskName, StyleName] = {}
    style_pool: list[StyleName] | None = Field(default=None, min_length=1)
    sigma: float = Field(default=_SIM.sigma, ge=0)
    deadband: float = Field(default=_SIM.deadband, ge=0, lt=1)
    delay: float = Field(default=_SIM.delay, ge=0)
    speed: float = Field(default=_SIM.speed, gt=0, le=1)
    gain: float = Field(default=_SIM.gain, gt=0)
    agree_cos: float = Field(default=_SIM.agree_cos, ge=-1, le=1)
    agree_speed: float = Field(default=_SIM.agree_speed, ge=0)
    probe_after: float = Field(default=_SIM.probe_after, gt=0)
    probe_backoff: float = Field(default=_SIM.probe_backoff, ge=1)
    probe_max: float = Field(default=_SIM.probe_max, gt=0)
    patience: float = Field(default=_SIM.patience, ge=0)
    arc_rise: float = _SIM.arc_rise
    cautious_speed: float = Field(default=_SIM.cautious_speed, gt=0, le=1)
    cautious_height: float = _SIM.cautious_height
    trust_rate: float = Field(default=_SIM.trust_rate, ge=0, le=1)
    trust_max: float = Field(default=_SIM.trust_max, ge=0, lt=1)
    impatience: float = Field(default=_SIM.impatience, ge=0)

    @model_validator(mode="after")
    def _consistent(self) -> SimulatedSpec:
        if self.probe_max < self.probe_after:
            raise _Problem(
                f"must be >= probe_after ({self.probe_after}), got {self.probe_max}", "probe_max"
            )
        try:
            self._build(self.style)
        except StudyError as exc:
            raise _Problem(str(exc)) from None
        return self

    def _build(self, style: str) -> SimulatedConfig:
        params = self.model_dump(exclude={"count", "style", "styles", "style_pool"})
        return SimulatedConfig(style=style, styles=dict(self.styles), **params)

    def config(self, seed: int | None = None) -> SimulatedConfig:
        """The participant config of one simulated participant.

        Args:
            seed: The participant's seed; required with ``style_pool``, from
                which it draws the participant's default style.

        Raises:
            ProtocolError: If :class:`SimulatedConfig` rejects the values.
            UsageError: With ``style_pool`` but no seed.
        """
        style = self.style
        if self.style_pool:
            if seed is None:
                raise UsageError("participants.simulated.style_pool: pass the participant's seed")
            style = self.style_pool[int(np.random.default_rng(seed).integers(len(self.style_pool)))]
        try:
            return self._build(style)
        except StudyError as exc:
            raise ProtocolError(str(exc), path="participants.simulated") from None


class RealSpec(_Model):
    """People at an input device.

    Attributes:
        input: ``joystick`` or ``keyboard`` (keys in the PyBullet window).
        ids: Pseudonyms of the expected participants (e.g. ``P07``); empty when
            they are given at session time.
    """

    input: InputName
    ids: list[Pseudonym] = []

    @model_validator(mode="after")
    def _unique(self) -> RealSpec:
        dup = _duplicate(self.ids)
        if dup is not None:
            raise _Problem(f"duplicate participant id {self.ids[dup]!r}", "ids", dup)
        return self


class Participants(_Model):
    """Exactly one of ``simulated`` or ``real``."""

    simulated: SimulatedSpec | None = None
    real: RealSpec | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> Participants:
        if (self.simulated is None) == (self.real is None):
            got = "both" if self.simulated is not None else "neither"
            raise _Problem(f"give exactly one of 'simulated' or 'real' (got {got})")
        return self

    @property
    def count(self) -> int:
        """Number of participants (real: the listed ids, 0 if given at session time)."""
        if self.simulated is not None:
            return self.simulated.count
        return len(self.real.ids) if self.real is not None else 0

    def ids(self) -> list[str]:
        """Pseudonyms: ``S01``, ``S02``... for simulated participants, else the listed ids."""
        if self.simulated is not None:
            return [f"S{i + 1:02d}" for i in range(self.simulated.count)]
        return list(self.real.ids) if self.real is not None else []


class Phase(_Model):
    """One part of the study (see the module docstring for what the runner does with it).

    Attributes:
        name: Unique phase name.
        tasks: Tasks of the phase.
        conditions: Conditions compared (each runs every task).
        trials_per_task: Trials of each task under each condition.
        order: ``blocked`` (all of task A, then task B), ``alternating``
            (A B A B) or ``random`` (a seeded permutation).
        retrain_every: Refit the models after this many trials of a task (0: never).
        data_scope: Interactions ``sari``, ``dagger`` and ``dropout`` learn from:
            ``all``, ``task`` or ``phase``.
        requires: Phases that must have run before (each earlier in the list).
        known_goals: The goal set ``bayes`` knows (goal tasks only).
        counterbalance: Overrides the protocol's ``counterbalance``.
    """

    name: Name
    tasks: list[TaskName] = Field(min_length=1)
    conditions: list[ConditionName] = Field(min_length=1)
    trials_per_task: int = Field(ge=1)
    order: OrderName = "blocked"
    retrain_every: int = Field(default=0, ge=0)
    data_scope: ScopeName = "all"
    requires: list[str] = []
    known_goals: list[GoalName] = []
    counterbalance: bool | None = None

    @model_validator(mode="after")
    def _consistent(self) -> Phase:
        for key in ("tasks", "conditions", "known_goals"):
            values = getattr(self, key)
            dup = _duplicate(values)
            if dup is not None:
                raise _Problem(f"{values[dup]!r} is listed twice", key, dup)
        if self.retrain_every > self.trials_per_task:
            raise _Problem(
                f"retrains every {self.retrain_every} trials, but there are only "
                f"{self.trials_per_task} trials per task (use 0..{self.trials_per_task})",
                "retrain_every",
            )
        if "bayes" in self.conditions and not self.known_goals:
            raise _Problem(
                f"required when 'bayes' is a condition: the goals it knows "
                f"(choose from: {', '.join(GOAL_TASKS)})",
                "known_goals",
            )
        return self

    @property
    def trials(self) -> int:
        """Trials of this phase for one participant."""
        return len(self.tasks) * self.trials_per_task * len(self.conditions)

    def scope_of(self, condition: str) -> str | None:
        """Data scope a condition's model learns from (None: it needs no model)."""
        if condition not in MODEL_CONDITIONS:
            return None
        return {"sari_task": "task", "sari_all": "all"}.get(condition, self.data_scope)


class Survey(_Model):
    """The Likert survey after the last phase.

    Attributes:
        scales: Items per scale (the paper's: recognize, replicate, return,
            improve, prefer).
        low: Lowest answer.
        high: Highest answer.
        synthetic: Simulated participants answer with a synthetic responder
            (answers flagged synthetic); without it they skip the survey.
    """

    scales: dict[Name, Annotated[int, Field(ge=1)]] = Field(min_length=1)
    low: int = 1
    high: int = 7
    synthetic: bool = False

    @model_validator(mode="after")
    def _range(self) -> Survey:
        if self.low >= self.high:
            raise _Problem(f"must be greater than low ({self.low}), got {self.high}", "high")
        return self

    @property
    def items(self) -> int:
        """Number of questions."""
        return sum(self.scales.values())


def _resolve_scene(data: dict[str, Any]) -> dict[str, Any]:
    """The full scene config as plain data, after :meth:`SceneConfig.from_mapping`."""
    for key, value in data.items():
        if key in OBJECTS:
            if not isinstance(value, Mapping):
                raise _Problem(f"expected a mapping of x, y (and yaw), got {value!r}", key)
            for axis in value:
                if axis not in _PLACEMENT_KEYS:
                    known = ", ".join(_PLACEMENT_KEYS)
                    raise _Problem(f"unknown key {axis!r} (known: {known})", key)
        elif key in ("table_x", "table_y") and not (isinstance(value, list) and len(value) == 2):
            raise _Problem(f"expected [low, high] [m], got {value!r}", key)
    try:
        config = SceneConfig.from_mapping(data)
    except SceneConfigError as exc:
        where, sep, reason = str(exc).partition(": ")
        if sep and where.startswith("scene."):
            raise _Problem(reason, where.removeprefix("scene.")) from None
        raise _Problem(str(exc)) from None
    out: dict[str, Any] = {}
    for key, value in asdict(config).items():
        if key in OBJECTS:
            for axis in _PLACEMENT_KEYS:
                number = value[axis]
                if isinstance(number, bool) or not isinstance(number, int | float):
                    raise _Problem(f"expected a number, got {number!r}", key, axis)
            out[key] = {axis: float(value[axis]) for axis in _PLACEMENT_KEYS}
        elif isinstance(value, tuple):
            out[key] = [float(v) for v in value]
        else:
            out[key] = float(value)
    return out


class Protocol(_Model):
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

    _source: str = PrivateAttr(default="<dict>")

    @field_validator("scene")
    @classmethod
    def _resolve(cls, value: dict[str, Any]) -> dict[str, Any]:
        return _resolve_scene(value)

    @model_validator(mode="after")
    def _consistent(self) -> Protocol:
        index: dict[str, int] = {}
        for i, phase in enumerate(self.phases):
            if phase.name in index:
                raise _Problem(f"duplicate phase name {phase.name!r}", "phases", i, "name")
            index[phase.name] = i
        for i, phase in enumerate(self.phases):
            for j, required in enumerate(phase.requires):
                where = ("phases", i, "requires", j)
                if required not in index:
                    raise _Problem(
                        f"unknown phase {required!r} (phases: {', '.join(index)})", *where
                    )
                if index[required] >= i:
                    raise _Problem(
                        f"phase {required!r} does not run before {phase.name!r}: "
                        f"a required phase must come earlier in the list",
                        *where,
                    )
            self._check_data(i)
        if self.survey is not None and self.survey.synthetic and self.participants.real is not None:
            raise _Problem(
                "a synthetic responder needs simulated participants", "survey", "synthetic"
            )
        return self

    def _check_data(self, i: int) -> None:
        """Refuse a model condition that could run before any data in its scope exists."""
        phase = self.phases[i]
        earlier = self.phases[:i]
        if phase.retrain_every > 0:
            return
        for j, condition in enumerate(phase.conditions):
            scope = phase.scope_of(condition)
            if scope is None:
                continue
            if j > 0 and not self.counterbalanced(phase):
                continue  # the conditions listed before it run first, on every task
            for task in phase.tasks:
                if scope == "all" and earlier:
                    continue
                if scope == "task" and any(task in q.tasks for q in earlier):
                    continue
                raise _Problem(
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
    def trials_per_participant(self) -> int:
        """Trials one participant runs over all phases."""
        return sum(phase.trials for phase in self.phases)

    def scene_config(self) -> SceneConfig:
        """The scene config (geometry is checked when the scene loads)."""
        return SceneConfig.from_mapping(self.scene)


# ---------------------------------------------------------------------- loading
class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node)
        try:
            duplicate = key in seen
        except TypeError:  # unhashable: let the safe constructor report it
            break
        if duplicate:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping",
                node.start_mark,
                f"found duplicate key {key!r}",
                key_node.start_mark,
            )
        seen.add(key)
    return loader.construct_mapping(node)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _error_line(err: Mapping[str, Any]) -> tuple[str, str]:
    """(path, reason) of one pydantic error, in protocol terms."""
    loc = tuple(err["loc"])
    problem = (err.get("ctx") or {}).get("error")
    kind = err["type"]
    if isinstance(problem, _Problem):
        return _format_path(loc + problem.path), problem.reason
    if kind == "missing":
        return _format_path(loc), "missing required key"
    if kind == "extra_forbidden":
        return _format_path(loc[:-1]), f"unknown key {loc[-1]!r}"
    value = err.get("input")
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        reason = "expected a mapping"
    elif kind == "list_type":
        reason = "expected a list"
    elif kind == "string_type":
        reason = "expected a string (quote it in YAML)"
    elif kind == "too_short":
        return _format_path(loc), f"expected at least {err['ctx']['min_length']} item(s), got none"
    elif kind == "string_pattern_mismatch":
        reason = "expected letters, digits, '_', '.' or '-', starting with a letter or digit"
    else:
        reason = str(err["msg"]).removeprefix("Value error, ")
    if value is None or isinstance(value, str | int | float | bool):
        reason += f" (got {value!r})"
    else:
        reason += f" (got a {type(value).__name__})"
    return _format_path(loc), reason


def _from_validation_error(exc: ValidationError, source: str) -> ProtocolError:
    errors = exc.errors()
    path, reason = _error_line(errors[0])
    if len(errors) > 1:
        reason += f" (and {len(errors) - 1} more)"
    return ProtocolError(reason, source=source, path=path or "top level")


def parse_protocol(data: Any, source: str = "<dict>") -> Protocol:
    """Validate plain data (e.g. a parsed YAML document) as a protocol.

    Args:
        data: The protocol as a mapping.
        source: Name used in error messages (the file it came from).

    Raises:
        ProtocolError: Naming ``source``, the key path and the reason.
    """
    if data is None:
        raise ProtocolError("the protocol is empty", source=source, path="top level")
    if not isinstance(data, Mapping):
        raise ProtocolError(
            f"expected a mapping of protocol keys (study, version, participants, phases, ...), "
            f"got a {type(data).__name__}",
            source=source,
            path="top level",
        )
    try:
        protocol = Protocol.model_validate(dict(data))
    except ValidationError as exc:
        raise _from_validation_error(exc, source) from None
    protocol._source = source
    return protocol


def load_protocol(path: str | Path) -> Protocol:
    """Read and validate a YAML protocol file.

    Raises:
        ProtocolError: For a missing or unreadable file, invalid YAML (with its
            line and column), a key given twice, or an invalid protocol.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProtocolError("no such file", source=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ProtocolError(f"cannot read the file ({exc})", source=source) from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = exc.problem or exc.context or "malformed"
        raise ProtocolError(f"invalid YAML: {what}", source=source, path=where) from None
    except yaml.YAMLError as exc:
        raise ProtocolError(f"invalid YAML: {exc}", source=source) from None
    return parse_protocol(data, source)


# ---------------------------------------------------------------------- identity
def protocol_sha256(protocol: Protocol) -> str:
    """SHA-256 of the resolved protocol as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(
        protocol.model_dump(mode="json"), sort_keys=True, separators=(",", ":"), allow_nan=False
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _child(node: Any, part: str, fail: Callable[[str], ProtocolError]) -> str | int:
    """The key or index that ``part`` names in ``node`` (``fail(reason)`` makes the error)."""
    if isinstance(node, dict):
        if part not in node:
            raise fail(f"unknown key {part!r} (known: {', '.join(map(str, node))})")
        return part
    if isinstance(node, list):
        if part.isdigit() and int(part) < len(node):
            return int(part)
        for i, item in enumerate(node):
            if isinstance(item, dict) and item.get("name") == part:
                return i
        raise fail(f"no item {part!r} (an index 0..{len(node) - 1} or a phase name)")
    if node is None:
        raise fail(f"cannot set {part!r} in a value that is not set (give the whole mapping)")
    raise fail(f"cannot set {part!r} in a {type(node).__name__} value")


def with_overrides(protocol: Protocol, **changes: Any) -> Protocol:
    """A copy of ``protocol`` with some values replaced, validated again.

    Keys are field names or dotted paths; list items by index or by name::

        with_overrides(p, seed=3, **{"participants.simulated.count": 2,
                                      "phases.learn.trials_per_task": 3})

    Raises:
        ProtocolError: For a path that does not exist or an invalid result.
    """
    data = protocol.model_dump(mode="python")
    for dotted, value in changes.items():

        def fail(reason: str, dotted: str = dotted) -> ProtocolError:
            return ProtocolError(reason, source=protocol.source, path=f"override {dotted!r}")

        *parents, last = dotted.split(".")
        node: Any = data
        for part in parents:
            node = node[_child(node, part, fail)]
        if isinstance(node, dict):
            node[last] = value  # a new key is reported by validation
        else:
            node[_child(node, last, fail)] = value
    return parse_protocol(data, f"{protocol.source} (with overrides)")


# ---------------------------------------------------------------------- ordering
def balanced_latin_square(n: int) -> list[list[int]]:
    """Williams design over ``n`` conditions: rows are condition orders.

    Every condition appears once per position in each square; for even ``n``
    every ordered pair of neighbours appears exactly once. For odd ``n`` the
    square is followed by its mirror (2n rows), so every ordered pair of
    neighbours appears exactly twice (``n = 1``: a single row).

    Raises:
        UsageError: For ``n < 1``.
    """
    if n < 1:
        raise UsageError(f"balanced_latin_square needs n >= 1, got {n}")
    first, low, high = [0], 1, n - 1
    while len(first) < n:
        first.append(low)
        low += 1
        if len(first) < n:
            first.append(high)
            high -= 1
    rows = [[(c + r) % n for c in first] for r in range(n)]
    if n % 2 == 1 and n > 1:
        rows += [row[::-1] for row in rows]
    return rows


def condition_order(phase: Phase, participant_index: int, counterbalance: bool) -> list[str]:
    """The order in which a participant runs a phase's conditions.

    Args:
        phase: The phase.
        participant_index: 0-based position of the participant in the study.
        counterbalance: Use row ``participant_index`` (cyclically) of the
            balanced Latin square; else the listed order.
    """
    if participant_index < 0:
        raise UsageError(f"participant_index must be >= 0, got {participant_index}")
    conditions = list(phase.conditions)
    if not counterbalance or len(conditions) == 1:
        return conditions
    rows = balanced_latin_square(len(conditions))
    return [conditions[k] for k in rows[participant_index % len(rows)]]


def trial_schedule(
    phase: Phase, conditions_order: Sequence[str], rng: np.random.Generator
) -> list[tuple[str, str, int]]:
    """Every trial of a phase for one participant, in the order run.

    Args:
        phase: The phase.
        conditions_order: The phase's conditions in this participant's order
            (:func:`condition_order`).
        rng: Used by ``random`` order only: one permutation of the condition's
            trials per condition, drawn in condition order.

    Returns:
        ``(condition, task, repetition)`` tuples; a task's repetitions count
        0, 1, ... in the order they are run.

    Raises:
        UsageError: If ``conditions_order`` is not a permutation of the phase's conditions.
    """
    if sorted(conditions_order) != sorted(phase.conditions):
        raise UsageError(
            f"conditions_order {list(conditions_order)} is not an order of "
            f"phase {phase.name!r}'s conditions {list(phase.conditions)}"
        )
    n = phase.trials_per_task
    out: list[tuple[str, str, int]] = []
    for condition in conditions_order:
        if phase.order == "alternating":
            tasks = [task for _ in range(n) for task in phase.tasks]
        else:
            tasks = [task for task in phase.tasks for _ in range(n)]
            if phase.order == "random":
                tasks = [tasks[k] for k in rng.permutation(len(tasks))]
        seen: dict[str, int] = {}
        for task in tasks:
            out.append((condition, task, seen.get(task, 0)))
            seen[task] = seen.get(task, 0) + 1
    return out


def _trials(n: int) -> str:
    return f"{n} trial" if n == 1 else f"{n} trials"


def describe(protocol: Protocol) -> str:
    """A short human summary: participants, phases, trials per participant and in total."""
    parts = protocol.participants
    if parts.simulated is not None:
        who = f"{parts.simulated.count} simulated participants"
    else:
        device = parts.real.input if parts.real is not None else "?"
        who = f"{parts.count or 'session-time'} real participants ({device})"
    lines = [
        f"{protocol.study} v{protocol.version} (sha256 {protocol_sha256(protocol)[:12]}): "
        f"{who}, seed {protocol.seed}"
    ]
    for i, phase in enumerate(protocol.phases, 1):
        notes = [phase.order]
        if len(phase.conditions) > 1:
            notes.append("counterbalanced" if protocol.counterbalanced(phase) else "fixed order")
        if phase.retrain_every:
            notes.append(f"retrain every {phase.retrain_every}")
        if any(c in ("sari", "dagger", "dropout") for c in phase.conditions):
            notes.append(f"data scope {phase.data_scope}")
        if phase.requires:
            notes.append(f"requires {', '.join(phase.requires)}")
        lines.append(
            f"  {i}. {phase.name}: {', '.join(phase.tasks)} x{phase.trials_per_task} | "
            f"{', '.join(phase.conditions)} | {'; '.join(notes)} -> {_trials(phase.trials)}"
        )
    if protocol.survey is not None:
        s = protocol.survey
        lines.append(
            f"  survey: {len(s.scales)} scales, {s.items} items, {s.low}-{s.high}"
            + (" (synthetic responder)" if s.synthetic else "")
        )
    per = protocol.trials_per_participant
    total = f"{per * parts.count}" if parts.count else "per participant only"
    lines.append(f"  trials: {per} per participant, {total} in total")
    return "\n".join(lines)
