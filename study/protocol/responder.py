"""The ``survey.responder`` section: how simulated participants answer the survey.

The fields are those of :class:`study.trial.survey.ResponderConfig` (the module
:mod:`study.trial.survey` documents both responders and the experience model);
``model: uniform`` is the old behaviour, and the default when the section is
left out.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from study.protocol.base import StrictModel
from study.trial.responder_config import EXPERIENCE_SCALES, ResponderConfig

__all__ = ["EXPERIENCE_SCALES", "Responder"]

_DEFAULT = ResponderConfig()


class Responder(StrictModel):
    """The synthetic responder (see :class:`~study.trial.survey.ResponderConfig`).

    Attributes:
        model: ``experience`` (answers follow what the participant experienced)
            or ``uniform`` (independent uniform answers).
        bias_sd: SD of the person-level bias [Likert points].
        noise_sd: SD of the item noise [Likert points].
        effort_gain: Likert points per unit effort benefit over No Assist.
        conflict_gain: Likert points per unit conflict fraction.
        wait_gain: Likert points per unit slowdown against No Assist.
        improve_gain: Likert points per unit effort taken off over the rounds.
    """

    bounds_prefix = "survey.responder."
    model: Literal["experience", "uniform"] = "uniform"
    bias_sd: float = Field(default=_DEFAULT.bias_sd, ge=0, allow_inf_nan=False)
    noise_sd: float = Field(default=_DEFAULT.noise_sd, ge=0, allow_inf_nan=False)
    effort_gain: float = Field(default=_DEFAULT.effort_gain, ge=0, allow_inf_nan=False)
    conflict_gain: float = Field(default=_DEFAULT.conflict_gain, ge=0, allow_inf_nan=False)
    wait_gain: float = Field(default=_DEFAULT.wait_gain, ge=0, allow_inf_nan=False)
    improve_gain: float = Field(default=_DEFAULT.improve_gain, ge=0, allow_inf_nan=False)

    def config(self) -> ResponderConfig:
        """The responder config the session uses."""
        return ResponderConfig(**self.model_dump())
