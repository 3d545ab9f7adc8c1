"""Assistant variants: conditions a protocol defines by kind and config overrides.

A protocol's ``assistants:`` section maps a condition name to an
:class:`AssistantVariant`: its ``kind`` (one of :data:`KINDS`), an optional data
``scope`` (``task`` or ``all``, like ``sari_task`` / ``sari_all``; default: the
phase's ``data_scope``), an optional ``label`` for the report, and ``config``,
overrides of any field of the kind's learner config (``SariConfig`` for
``sari`` and ``dropout``, ``DaggerConfig``, ``BayesConfig``), nested configs as
nested mappings::

    assistants:
      sari_nogate:
        kind: sari
        scope: all
        config: {arbitration: {agreement_window: 0}}

:func:`learner_config` is the one place a kind and layers of nested overrides
become a learner config; protocol validation and the runner both use it, so a
variant that loads is a variant that runs. An error names the key path below
the overrides (``arbitration.agreement_windw: unknown field (known: ...)``).
The built-in conditions are variants too (:data:`BUILTIN`), with no overrides.
Each kind's config class, presets and factory come from the registry
(:data:`study.protocol.kinds.ASSISTANT_KINDS`); the assistant classes are
imported only when a config is built, so loading a protocol without variants
does not load torch.

The learners that train a policy (``sari``, ``dropout``, ``dagger``) carry their
training recipe as a nested config, ``recipe`` (:class:`assist.recipe_config.Recipe`:
``batch``, ``lr``, ``lr_final``, ``state_noise``, ``correction_gain``,
``kl_weight``, ``earlier_prefix``, ``trainer``). Its fields may also be given
flat, at the top of the overrides (``{state_noise: 0.0}``, as protocols and run
``train`` mappings were first written, and stay recorded): :func:`learner_config`
moves them under ``recipe`` in each layer before the layers are merged
(:func:`assist.recipe_config.nested`, the one place), and refuses a field given
both ways in one layer (``recipe.lr: given both flat (lr) and under recipe``).
A protocol's text, and so its sha256, keeps the form it was written in.

A variant's ``recipe`` (one of :data:`RECIPES`) picks whose implementation of
its kind it is: ``sari`` (the default, left out of the resolved protocol) or
``authors``, what the paper's authors' public code ran (:mod:`assist.authors`:
``AuthorsConfig`` for ``sari``, ``dagger`` and ``dropout``, whose
:data:`AUTHORS_PRESETS` make them behaviour cloning and MC dropout, the latter
:class:`assist.authors.AuthorsDropout`, its beta from the spread of its sampled
actions as in the return experiment's row; ``AuthorsBayesConfig`` for ``bayes``).
Its ``config`` then overrides single choices of that recipe
(``{recipe: authors, kind: sari, config: {gain: 1.0}}``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Annotated, Any, Protocol

from pydantic import Field, model_validator

from study.protocol.base import StrictModel
from study.protocol.errors import Problem
from study.protocol.kinds import ASSISTANT_KINDS, KINDS, MODEL_KINDS, RECIPES, kind_of
from study.protocol.names import GOAL_TASKS, one_of

__all__ = [
    "AUTHORS_PRESETS",
    "BUILTIN",
    "KINDS",
    "MODEL_KINDS",
    "RECIPES",
    "AssistantVariant",
    "check_phase_conditions",
    "check_variant_names",
    "config_class",
    "learner_config",
    "merged",
]

AUTHORS_PRESETS: Mapping[str, Mapping[str, Any]] = MappingProxyType(
    {
        name: row.recipes["authors"].preset
        for name, row in ASSISTANT_KINDS.items()
        if "authors" in row.recipes
    }
)
"""The authors' recipe of each kind that has one, as overrides of their config's defaults
(from :data:`study.protocol.kinds.ASSISTANT_KINDS`)."""

VARIANT_SCOPES = ("task", "all")
"""Data scopes a variant may fix (else the phase's ``data_scope`` applies)."""


class AssistantVariant(StrictModel):
    """One condition's assistant: its kind, data scope, label and config overrides.

    Attributes:
        kind: One of :data:`KINDS`.
        recipe: One of :data:`RECIPES`.
        scope: ``task`` or ``all`` for a model kind; None: the phase's ``data_scope``.
        config: Overrides of the kind's learner config (nested configs as mappings).
        label: Name of the condition in the report (None: the condition's name).
    """

    kind: Annotated[str, one_of("kind", KINDS)]
    recipe: Annotated[str, one_of("recipe", RECIPES)] = "sari"
    scope: Annotated[str, one_of("scope", VARIANT_SCOPES)] | None = None
    config: dict[str, Any] = Field(default_factory=dict)
    label: str | None = None

    omitted_when_default = ("recipe",)

    @model_validator(mode="after")
    def _valid_config(self) -> AssistantVariant:
        if self.scope is not None and not ASSISTANT_KINDS[self.kind].learns:
            raise Problem(
                f"a {self.kind} assistant learns from no recorded data; scope applies to "
                f"the kinds {', '.join(MODEL_KINDS)}",
                "scope",
            )
        if "seed" in self.config:
            raise Problem("set by the runner for every fit (from the run seed)", "config", "seed")
        try:
            ASSISTANT_KINDS[self.kind].recipe(self.recipe)
        except Problem as err:
            raise Problem(err.reason, "recipe") from None
        try:
            learner_config(self.kind, self.config, recipe=self.recipe)
        except Problem as err:
            raise Problem(err.reason, "config", *err.path) from None
        return self

    @property
    def learns(self) -> bool:
        """Whether the condition needs a model fit on recorded interactions."""
        return ASSISTANT_KINDS[self.kind].learns


def _builtin(kind: str, scope: str | None = None) -> AssistantVariant:
    # constructed without validation: no config to check, and no assistant class to import
    return AssistantVariant.model_construct(
        kind=kind, recipe="sari", scope=scope, config={}, label=None
    )


BUILTIN: Mapping[str, AssistantVariant] = MappingProxyType(
    {
        "noassist": _builtin("noassist"),
        "bayes": _builtin("bayes"),
        "sari": _builtin("sari"),
        "sari_task": _builtin("sari", "task"),
        "sari_all": _builtin("sari", "all"),
        "dagger": _builtin("dagger"),
        "dropout": _builtin("dropout"),
    }
)
"""Every built-in condition as a variant (the names :data:`analysis.schema.CONDITIONS` lists)."""


def config_class(kind: str, recipe: str = "sari") -> type | None:
    """The learner config dataclass of ``kind`` under ``recipe`` (None for ``noassist``).

    Raises:
        Problem: If the kind or the recipe is unknown, or the kind has no such recipe.
    """
    return kind_of(kind).recipe(recipe).config_class()


def merged(*layers: Mapping[str, Any]) -> dict[str, Any]:
    """The layers of overrides merged, later ones winning, nested mappings key by key."""
    out: dict[str, Any] = {}
    for layer in layers:
        for key, value in layer.items():
            old = out.get(key)
            if isinstance(old, Mapping) and isinstance(value, Mapping):
                out[key] = merged(old, value)
            else:
                out[key] = value
    return out


def learner_config(kind: str, *layers: Mapping[str, Any], recipe: str = "sari") -> Any:
    """The learner config of ``kind`` with the override ``layers`` applied (later wins).

    Args:
        kind: One of :data:`KINDS`.
        layers: Mappings of config fields; a nested config (``arbitration``,
            ``deform``) is a nested mapping of its fields.
        recipe: One of :data:`RECIPES`; ``authors`` starts from the kind's
            :data:`AUTHORS_PRESETS`.

    Returns:
        A ``SariConfig``, ``DaggerConfig`` or ``BayesConfig``; None for ``noassist``.

    Raises:
        Problem: With the key path below the overrides: an unknown field (the
            known ones listed), a value of the wrong type, or one the config's
            own checks refuse.
    """
    implementation = kind_of(kind).recipe(recipe)
    cls = implementation.config_class()
    layers = (implementation.preset, *layers)
    if cls is None:
        values = merged(*layers)
        if values:
            raise Problem(f"a {kind} condition has no config", next(iter(values)))
        return None
    from assist.recipe_config import LayoutError, nested

    try:
        values = merged(*(nested(cls, layer) for layer in layers))
    except LayoutError as err:
        raise Problem(str(err), *err.path) from None
    return _build(cls, values, ())


def _default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None


def _build(cls: type, values: Any, path: tuple[str | int, ...], base: Any = None) -> Any:
    """``cls`` with ``values`` checked key by key (on top of the instance ``base``, if given)."""
    if not isinstance(values, Mapping):
        raise Problem(f"expected a mapping, got {values!r}", *path)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs: dict[str, Any] = {}
    for key, value in values.items():
        if key not in fields:
            from assist.recipe_config import RECIPE_KEYS, has_recipe

            also = f"; flat too: {', '.join(RECIPE_KEYS)}" if has_recipe(cls) else ""
            raise Problem(f"unknown field (known: {', '.join(fields)}{also})", *path, str(key))
        default = _default(fields[key])
        where = (*path, key)
        if dataclasses.is_dataclass(default):  # a nested config: over its field's default
            kwargs[key] = _build(type(default), value, where, default)
        else:
            kwargs[key] = _typed(value, default, where)
    from assist.errors import AssistError

    try:
        return cls(**kwargs) if base is None else dataclasses.replace(base, **kwargs)
    except (AssistError, ValueError, TypeError) as err:
        raise _refused(cls.__name__, str(err), kwargs, path) from None


def _refused(
    name: str, message: str, kwargs: Mapping[str, Any], path: tuple[str | int, ...]
) -> Problem:
    """A config's own check as a :class:`Problem`, at the field when it names one field."""
    message = message.split(f" ({name}(")[0]  # the configs append their whole repr
    bad = message.removeprefix(f"{name}: out of range: ")
    if bad != message and bad in kwargs:
        return Problem(f"out of range for {name} (got {kwargs[bad]!r})", *path, bad)
    return Problem(message, *path)


def _typed(value: Any, default: Any, path: tuple[str | int, ...]) -> Any:
    """``value`` checked against the type of the field's ``default`` (lists become tuples)."""
    if isinstance(default, bool):
        ok, want = isinstance(value, bool), "true or false"
    elif isinstance(default, int):
        ok, want = isinstance(value, int) and not isinstance(value, bool), "a whole number"
    elif isinstance(default, float):
        ok, want = isinstance(value, int | float) and not isinstance(value, bool), "a number"
        value = float(value) if ok else value
    elif isinstance(default, str):
        ok, want = isinstance(value, str), "a string"
    elif isinstance(default, tuple):
        ok = isinstance(value, list | tuple) and len(value) == len(default)
        want = f"a list of {len(default)}"
        if ok:
            pairs = enumerate(zip(value, default, strict=True))
            return tuple(_typed(v, d, (*path, i)) for i, (v, d) in pairs)
    else:  # a None default: the config's own check decides
        return tuple(value) if isinstance(value, list) else value
    if not ok:
        raise Problem(f"expected {want}, got {value!r}", *path)
    return value


class _PhaseLike(Protocol):
    @property
    def name(self) -> str: ...

    @property
    def conditions(self) -> Sequence[str]: ...

    @property
    def known_goals(self) -> Sequence[str]: ...


def check_variant_names(assistants: Mapping[str, AssistantVariant]) -> None:
    """Refuse a variant whose name is a built-in condition's.

    Raises:
        Problem: At the variant's name.
    """
    for name in assistants:
        if name in BUILTIN:
            raise Problem(
                f"{name!r} is a built-in condition; give the variant another name "
                f"(built-ins: {', '.join(BUILTIN)})",
                name,
            )


def check_phase_conditions(
    phases: Sequence[_PhaseLike], assistants: Mapping[str, AssistantVariant]
) -> None:
    """Refuse an unknown phase condition, or a Bayes variant in a phase without known goals.

    Raises:
        Problem: With the key path from the protocol's top.
    """
    known = [*BUILTIN, *assistants]
    for i, phase in enumerate(phases):
        for j, condition in enumerate(phase.conditions):
            if condition not in known:
                raise Problem(
                    f"unknown condition {condition!r} (known: {', '.join(known)})",
                    "phases",
                    i,
                    "conditions",
                    j,
                )
            variant = assistants.get(condition) or BUILTIN[condition]
            if ASSISTANT_KINDS[variant.kind].needs_goals and not phase.known_goals:
                raise Problem(
                    f"required when {condition!r} (a {variant.kind} assistant) is a condition: the "
                    f"goals it knows (choose from: {', '.join(GOAL_TASKS)})",
                    "phases",
                    i,
                    "known_goals",
                )
