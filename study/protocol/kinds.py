"""The registry of assistant kinds: what each kind is, its configs and how it is built.

:data:`ASSISTANT_KINDS` has one row (:class:`Kind`) per kind a condition can be:
whether it learns from recorded interactions (a model kind, with a data
scope), whether it is built over a phase's known goals, and its recipes. A
recipe (:class:`Implementation`) names its config class, the run's ``train``
layer that overrides it, its preset (the overrides of the config's defaults
that make it this kind: the authors' behaviour cloning is their learned
assistant with ``policy: state``) and the factory that builds the assistant
from a config. Protocol validation (:mod:`study.protocol.assistants`), the
runner (:mod:`study.run.learners`) and tuning (:mod:`study.experiments.tune`)
read this table; none of them branches on a kind's name.

Classes are named ``module:Name`` and imported when first used, so loading a
protocol does not load torch.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from study.protocol.errors import Problem

RECIPES = ("sari", "authors")
"""Whose implementation a variant runs: sari's (the default) or the paper's authors'."""


def imported(path: str) -> Any:
    """The object ``module:name`` names (imported now)."""
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class Goals:
    """What an assistant over known goals is built with.

    Attributes:
        points: The goals' end-effector positions (G, 3) [m].
        names: One name per goal.
        kinematics: The arm's kinematics.
        dt: The control period [s].
    """

    points: Any
    names: Sequence[str]
    kinematics: Any
    dt: float


Factory = Callable[[Any, Goals | None], Any]
"""Builds an assistant from its config (None for a kind without one) and, for a kind
over known goals, the goals."""


def learner(path: str) -> Factory:
    """A factory calling the class at ``path`` with the config alone."""

    def build(config: Any, goals: Goals | None = None) -> Any:
        return imported(path)(config)

    return build


def over_goals(path: str, with_dt: bool = False) -> Factory:
    """A factory calling the class at ``path`` over known goals.

    Its arguments: the goals, their names, the config, the kinematics (and with
    ``with_dt`` the control period).
    """

    def build(config: Any, goals: Goals | None = None) -> Any:
        if goals is None:
            raise Problem(f"{path.split(':')[1]} is built over known goals; none given")
        extra = (goals.dt,) if with_dt else ()
        return imported(path)(goals.points, list(goals.names), config, goals.kinematics, *extra)

    return build


def no_assist(config: Any, goals: Goals | None = None) -> Any:
    """The assistant that never acts."""
    return imported("assist.base:NoAssist")()


@dataclass(frozen=True)
class Implementation:
    """One recipe of a kind.

    Attributes:
        config: ``module:Name`` of its config dataclass (None: the kind has no config).
        factory: Builds the assistant from a config (:data:`Factory`).
        train: The key of a run's ``train`` mapping whose overrides apply to it
            (None: none apply).
        preset: Overrides of the config's defaults that make the config this kind.
    """

    config: str | None
    factory: Factory
    train: str | None = None
    preset: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    def config_class(self) -> type | None:
        """The config dataclass (imported now; None: no config)."""
        return None if self.config is None else imported(self.config)

    def build(self, config: Any, goals: Goals | None = None) -> Any:
        """The assistant of ``config`` (:func:`study.protocol.assistants.learner_config`)."""
        return self.factory(config, goals)


@dataclass(frozen=True)
class Kind:
    """One kind of assistant.

    Attributes:
        name: Its name in protocols.
        learns: Fit on recorded interactions (a model kind; it has a data scope).
        needs_goals: Built over a phase's known goals (the phase must name them).
        recipes: Its implementations by recipe name (:data:`RECIPES`; ``sari`` always).
    """

    name: str
    learns: bool
    needs_goals: bool
    recipes: Mapping[str, Implementation]

    def recipe(self, name: str) -> Implementation:
        """The implementation of recipe ``name``.

        Raises:
            Problem: If the recipe is unknown, or this kind has no such recipe.
        """
        if name not in RECIPES:
            raise Problem(f"unknown recipe {name!r} (known: {', '.join(RECIPES)})")
        if name not in self.recipes:
            two = ", ".join(k for k, row in ASSISTANT_KINDS.items() if len(row.recipes) > 1)
            raise Problem(f"a {self.name} assistant has one recipe (kinds with two: {two})")
        return self.recipes[name]


_AUTHORS = "assist.authors:AuthorsConfig"


def _model_kind(
    name: str, config: str, assistant: str, train: str, authors: str, **preset: Any
) -> Kind:
    """A kind fit on recorded interactions: sari's recipe, and the authors' with ``preset``."""
    recipes = {
        "sari": Implementation(config, learner(assistant), train),
        "authors": Implementation(_AUTHORS, learner(authors), "authors", MappingProxyType(preset)),
    }
    return Kind(name, learns=True, needs_goals=False, recipes=MappingProxyType(recipes))


ASSISTANT_KINDS: Mapping[str, Kind] = MappingProxyType(
    {
        "sari": _model_kind(
            "sari",
            "assist.sari:SariConfig",
            "assist.sari:SariAssistant",
            "sari",
            "assist.authors:AuthorsAssistant",
        ),
        # the authors' behaviour cloning: their learned assistant without the encoder
        "dagger": _model_kind(
            "dagger",
            "assist.dagger:DaggerConfig",
            "assist.dagger:DAgger",
            "dagger",
            "assist.authors:AuthorsAssistant",
            policy="state",
        ),
        # the encoder-decoder with dropout judging itself by the spread of its samples:
        # sari's (trained on the sari layer of a run), or the authors' (their 0.1)
        "dropout": _model_kind(
            "dropout",
            "assist.sari:SariConfig",
            "assist.dropout:DropoutDAgger",
            "sari",
            "assist.authors:AuthorsDropout",
            dropout=0.1,
        ),
        "bayes": Kind(
            "bayes",
            learns=False,
            needs_goals=True,
            recipes=MappingProxyType(
                {
                    "sari": Implementation(
                        "assist.bayes:BayesConfig", over_goals("assist.bayes:Bayes"), "bayes"
                    ),
                    "authors": Implementation(
                        "assist.authors:AuthorsBayesConfig",
                        over_goals("assist.authors:AuthorsBayes", with_dt=True),
                    ),
                }
            ),
        ),
        "noassist": Kind(
            "noassist",
            learns=False,
            needs_goals=False,
            recipes=MappingProxyType({"sari": Implementation(None, no_assist)}),
        ),
    }
)
"""Every kind of assistant a condition can be."""

KINDS = tuple(ASSISTANT_KINDS)
"""Kinds of assistant a condition can be."""

MODEL_KINDS = tuple(name for name, row in ASSISTANT_KINDS.items() if row.learns)
"""Kinds fit on recorded interactions (they have a data scope)."""


def kind_of(name: str) -> Kind:
    """The registry's row of kind ``name``.

    Raises:
        Problem: If the kind is unknown.
    """
    if name not in ASSISTANT_KINDS:
        raise Problem(f"unknown kind {name!r} (known: {', '.join(KINDS)})")
    return ASSISTANT_KINDS[name]
