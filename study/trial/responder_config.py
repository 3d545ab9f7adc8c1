"""How a simulated participant answers the survey: the responder's settings.

The protocol's ``survey.responder`` section reads these (without loading the
responder's analysis); :mod:`study.trial.survey` holds the responders themselves
and documents the experience model the gains enter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from study.errors import StudyError

RESPONDERS: tuple[str, ...] = ("experience", "uniform")
"""Names of the synthetic responders."""
EXPERIENCE_SCALES: tuple[str, ...] = ("recognize", "replicate", "return", "improve", "prefer")
"""The scales the experience responder answers."""
GAINS = ("effort_gain", "conflict_gain", "wait_gain", "improve_gain")
"""The experience model's gains [Likert points per unit of their feature]."""


@dataclass(frozen=True)
class ResponderConfig:
    """How a simulated participant answers the survey (see the module docstring).

    Attributes:
        model: ``experience`` or ``uniform``.
        bias_sd: SD of the person-level bias [Likert points].
        noise_sd: SD of the item noise [Likert points].
        effort_gain: Likert points per unit effort benefit.
        conflict_gain: Likert points per unit conflict fraction.
        wait_gain: Likert points per unit slowdown.
        improve_gain: Likert points per unit improvement over rounds.
    """

    model: str = "uniform"
    bias_sd: float = 0.5
    noise_sd: float = 0.7
    effort_gain: float = 3.0
    conflict_gain: float = 4.0
    wait_gain: float = 2.0
    improve_gain: float = 3.0

    def __post_init__(self) -> None:
        """Refuse an unknown model and negative or non-finite parameters."""
        if self.model not in RESPONDERS:
            raise StudyError(f"unknown responder {self.model!r} (known: {', '.join(RESPONDERS)})")
        for name in ("bias_sd", "noise_sd", *GAINS):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise StudyError(f"responder {name} must be finite and >= 0, got {value}")
