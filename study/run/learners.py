"""The assistant of each trial: a learned model of the phase, Bayes over known goals, or none.

Every learned model is fit with a seed of its own (:data:`study.run.seeds.MODEL_TAG`
and its round). By default each round is fit from scratch, so a fit depends only on
its data and its seed. With ``SariConfig.warm_start`` a round of the learned
assistant continues from the previous round of the same model (``warm_steps``
steps), so it depends on every round of that model before it: :class:`Model`
keeps each round's data and seed, and when the previous round's weights are not
in memory (a resumed run) it refits the chain from the model's first round.
Either way a resumed run refits exactly what an uninterrupted one fit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from assist.base import Assistant
from assist.bayes import Bayes
from assist.data import Interaction
from assist.errors import AssistError
from assist.sari import SariAssistant
from robot.scene import Scene
from study.errors import UsageError
from study.protocol import Phase
from study.protocol.assistants import AssistantVariant, learner_config
from study.protocol.kinds import Goals, kind_of
from study.run.kinematics import PandaKinematics

SARI_CONDITIONS = ("sari", "sari_task", "sari_all")
"""Conditions whose model is the learned assistant."""

FAST_STEPS = {"steps": 1500, "disc_steps": 1400, "warm_steps": 300, "holdout": 0.0}
"""Step counts of the ``fast`` profile (``sari bench fit`` compares them with the paper's).

A round from scratch takes 1500 encoder-decoder steps (the paper 2500) and trains
the discriminator 1400 steps on all interactions at once (the paper: 1000 on 80 %,
its held-out AUC, then 400 on all; the AUC is a diagnostic no analysis reads, and
measuring it prepares the discriminator's data three times); a warm refit takes 300
of each. Chosen on held-out action error and AUC (``notes``: bench fit), not tuned
on any hypothesis.
"""

TRAINING_PROFILES: Mapping[str, Mapping[str, Mapping[str, Any]]] = MappingProxyType(
    {
        "paper": MappingProxyType({}),
        "fast": MappingProxyType(
            {
                "sari": MappingProxyType({"warm_start": True, "trainer": "lean", **FAST_STEPS}),
                "dagger": MappingProxyType({"steps": FAST_STEPS["steps"], "trainer": "lean"}),
            }
        ),
    }
)
"""Named training settings of the learned policies (config overrides by learner).

``paper``: every round from scratch with the full step counts. ``fast``: the
learned assistant's refits continue from the previous round, and every learner
takes fewer steps (DAgger as many as the encoder-decoder, the shared recipe),
each computed by the lean step (``trainer: lean``, :mod:`assist.lean`: the same
loss, gradient and Adam update to float rounding, without autograd's overhead).
``sari bench fit`` measures both on the same held-out interactions, ``sari bench
study`` the study's results. A run's ``train`` mapping names its profile
(``{"profile": "fast"}``); its explicit ``train["sari"]`` / ``train["dagger"]``
fields override the profile's.
"""

DEFAULT_PROFILE = "fast"
"""The profile a new run records when its ``train`` names none (a run recorded
without one, from before profiles existed, trains as ``paper``)."""


def with_profile(train: Mapping[str, Any]) -> dict[str, Any]:
    """``train`` with its profile's overrides under its own fields.

    Raises:
        UsageError: If the profile is unknown.
    """
    name = str(train.get("profile", "paper"))
    if name not in TRAINING_PROFILES:
        known = ", ".join(sorted(TRAINING_PROFILES))
        raise UsageError(f"unknown training profile {name!r} (known: {known})")
    out = {k: v for k, v in train.items() if k != "profile"}
    for learner, overrides in TRAINING_PROFILES[name].items():
        out[learner] = {**overrides, **train.get(learner, {})}
    return out


def new_learner(variant: AssistantVariant, seed: int, train: Mapping[str, Any]) -> Assistant:
    """An unfitted model of a condition's assistant, with the config overrides applied.

    Args:
        variant: The condition's assistant (:meth:`study.protocol.Protocol.variant`),
            of a model kind (``sari``, ``dagger`` or ``dropout``).
        seed: The fit's seed.
        train: Run-wide overrides by learner, the layer each recipe names in the
            registry (:data:`study.protocol.kinds.ASSISTANT_KINDS`): ``{"sari":
            {...SariConfig fields}, "dagger": {...DaggerConfig fields}, "authors":
            {...AuthorsConfig fields}}`` (nested configs as mappings, the recipe's
            fields flat or under ``recipe``); the variant's own ``config`` is
            applied over them.
    """
    return built(variant, train, {"seed": int(seed)})


def built(
    variant: AssistantVariant,
    train: Mapping[str, Any],
    last: Mapping[str, Any] | None = None,
    goals: Goals | None = None,
) -> Assistant:
    """The assistant of ``variant`` as the registry builds it.

    Its config is the recipe's preset, the run's ``train`` layer the registry names
    for it, the variant's ``config`` and ``last``, in that order
    (:func:`study.protocol.assistants.learner_config`).
    """
    implementation = kind_of(variant.kind).recipe(variant.recipe)
    layer = train.get(implementation.train, {}) if implementation.train else {}
    config = learner_config(variant.kind, layer, variant.config, last or {}, recipe=variant.recipe)
    assistant: Assistant = implementation.build(config, goals)
    return assistant


@dataclass
class Model:
    """One learned assistant of a phase: its current round and the data it is fit on.

    Attributes:
        assistant: The model (refit at each round).
        round: The training round it is at (None: not trained yet).
        data: The interactions of its current round.
        seed: The seed of its current round's fit.
        fitted: Whether ``assistant`` is fit on ``data`` (False until a trial needs it).
        rounds: Data and seed of each of this model's rounds so far, oldest first.
        held: Index in ``rounds`` of the round ``assistant`` holds the fit of (None: none).
    """

    assistant: Assistant
    round: int | None = None
    data: list[Interaction] | None = None
    seed: int = 0
    fitted: bool = True
    rounds: list[tuple[list[Interaction], int]] = field(default_factory=list)
    held: int | None = None

    def next_round(self, round: int, data: list[Interaction], seed: int) -> None:
        """Start training round ``round`` on ``data`` with ``seed`` (fit later, by :meth:`fit`)."""
        self.round, self.data, self.seed, self.fitted = round, data, seed, False
        self.rounds.append((data, seed))

    def fit(self, condition: AssistantVariant, train: Mapping[str, Any]) -> None:
        """Fit this round's model of ``condition`` on this round's data with this round's seed.

        A warm-started learned assistant (``SariConfig.warm_start``) continues from
        the previous round; rounds whose fit is not held (after a resume) are
        refit first, from the model's first round on.
        """
        train = with_profile(train)
        rounds = self.rounds or [(self.data or [], self.seed)]
        target = len(rounds) - 1
        first = new_learner(condition, rounds[target][1], train)
        warm = isinstance(first, SariAssistant) and first.config.warm_start
        start = target
        if warm and target > 0:
            start = 0 if self.held is None or self.held >= target else self.held + 1
        previous = self.assistant
        for i in range(start, target + 1):
            data, seed = rounds[i]
            learner = first if i == target else new_learner(condition, seed, train)
            if warm and i > 0 and isinstance(learner, SariAssistant):
                if not isinstance(previous, SariAssistant):  # pragma: no cover - held above
                    raise AssistError("warm start: the previous round is not a learned assistant")
                learner.continue_from(previous)
                learner.fit(data, warm_start=True)
            else:
                learner.fit(data)
            previous = learner
        self.assistant = previous
        self.held = target
        self.fitted = True


def assistant_for(
    model: Model | None,
    condition: AssistantVariant,
    scene: Scene,
    phase: Phase,
    bayes: Bayes | None,
    train: Mapping[str, Any],
) -> Assistant:
    """The assistant a trial of ``condition`` runs with.

    Args:
        model: The phase's model for this condition and task (None: no model condition).
        condition: The trial's condition's assistant.
        scene: The scene (Bayes's goal configurations come from it).
        phase: The phase (its known goals).
        bayes: The phase's Bayes assistant of this condition, if one was made already.
        train: Learner config overrides (``{"bayes": {...}}`` for Bayes; the
            authors' Bayes takes none from the run).
    """
    if model is not None:
        if not model.fitted:
            model.fit(condition, train)
        return model.assistant
    goals = None
    if kind_of(condition.kind).needs_goals:
        if bayes is not None:
            return bayes
        points = np.array([scene.target(g) for g in phase.known_goals])
        kinematics = PandaKinematics(scene.panda)
        goals = Goals(points, list(phase.known_goals), kinematics, scene.panda.dt)
    return built(condition, train, goals=goals)
