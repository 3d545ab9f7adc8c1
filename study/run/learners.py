"""The assistant of each trial: a learned model of the phase, Bayes over known goals, or none.

Every learned model is fit from scratch with a seed of its own
(:data:`study.run.seeds.MODEL_TAG` and its round), so a fit depends only on its
data and its seed, and a resumed run refits exactly what an uninterrupted one fit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from assist.base import Assistant, NoAssist
from assist.bayes import Bayes
from assist.dagger import DAgger
from assist.data import Interaction
from assist.dropout import DropoutDAgger
from assist.sari import SariAssistant
from robot.scene import Scene
from study.protocol import Phase
from study.protocol.assistants import AssistantVariant, learner_config
from study.run.kinematics import PandaKinematics

SARI_CONDITIONS = ("sari", "sari_task", "sari_all")
"""Conditions whose model is the learned assistant."""


def new_learner(variant: AssistantVariant, seed: int, train: Mapping[str, Any]) -> Assistant:
    """An unfitted model of a condition's assistant, with the config overrides applied.

    Args:
        variant: The condition's assistant (:meth:`study.protocol.Protocol.variant`),
            of a model kind (``sari``, ``dagger`` or ``dropout``).
        seed: The fit's seed.
        train: Run-wide overrides ``{"sari": {...SariConfig fields}, "dagger":
            {...DaggerConfig fields}}`` (nested configs as mappings); the variant's
            own ``config`` is applied over them.
    """
    layer = train.get("dagger" if variant.kind == "dagger" else "sari", {})
    config = replace(learner_config(variant.kind, layer, variant.config), seed=seed)
    if variant.kind == "sari":
        return SariAssistant(config)
    if variant.kind == "dropout":  # the learned assistant's own encoder-decoder
        return DropoutDAgger(config)
    return DAgger(config)


@dataclass
class Model:
    """One learned assistant of a phase: its current round and the data it is fit on.

    Attributes:
        assistant: The model (refit from scratch at each round).
        round: The training round it is at (None: not trained yet).
        data: The interactions of its current round.
        seed: The seed of its current round's fit.
        fitted: Whether ``assistant`` is fit on ``data`` (False until a trial needs it).
    """

    assistant: Assistant
    round: int | None = None
    data: list[Interaction] | None = None
    seed: int = 0
    fitted: bool = True

    def fit(self, condition: AssistantVariant, train: Mapping[str, Any]) -> None:
        """Fit a new model of ``condition`` on this round's data with this round's seed."""
        self.assistant = new_learner(condition, self.seed, train)
        self.assistant.fit(self.data or [])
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
        train: Learner config overrides (``{"bayes": {...}}`` for Bayes).
    """
    if model is not None:
        if not model.fitted:
            model.fit(condition, train)
        return model.assistant
    if condition.kind == "bayes":
        if bayes is None:
            goals = np.array([scene.target(g) for g in phase.known_goals])
            kinematics = PandaKinematics(scene.panda)
            config = learner_config("bayes", train.get("bayes", {}), condition.config)
            bayes = Bayes(goals, list(phase.known_goals), config, kinematics)
        return bayes
    return NoAssist()
