"""How a simulated participant differs from one trial to the next: spread, practice, fatigue.

A real person does not repeat a movement exactly. Before every trial a
simulated participant draws its trial's own values (:class:`TrialDraw`) from a
child of the trial's seed sequence, so the draws are as reproducible as the
trial and leave the trial's joystick-noise stream untouched:

- cruise speed: the participant's ``speed`` times ``exp(speed_cv * z)``;
- reaction delay: ``delay`` times ``exp(delay_cv * z)`` (seen with a lag of whole
  control steps rounded down, see :meth:`SimulatedParticipant.reset
  <study.people.simulated.SimulatedParticipant.reset>`);
- path shape: the via point's height (``arc_rise`` of the arc style, the
  descent height ``cautious_height`` of the cautious one) plus ``via_sd * z``
  (at least 0), and a sideways offset ``lateral_sd * z`` of the via point
  (for the direct style, a via point half way that is only offset sideways);
- start hesitation: an extra wait before the first input, exponential with
  mean ``hesitation``;

with independent standard normal ``z``. On top, practice and fatigue stretch
the time the participant needs (:func:`time_factor`): by the power law of
practice the ``k``-th trial of a task takes ``1 + practice_gain * k **
-practice_rate`` times as long as the practised participant's, and from the
session's ``fatigue_onset``-th trial on every further trial adds
``fatigue_rate`` to that factor. The factor divides the cruise deflection, which
is then capped at full deflection (the joystick's stop: a participant already
at full deflection can vary only downwards).

With every spread, gain and rate at 0 (the defaults) nothing is drawn and the
values are the participant's own: the participant is the one of before, bit for
bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from study.people.config import SimulatedConfig
from study.people.table import SPREADS

_OFF: dict[str, float] = {name: 0.0 for name in SPREADS} | {
    "practice_gain": 0.0,
    "practice_rate": 0.5,
    "fatigue_onset": 0.0,
    "fatigue_rate": 0.0,
}
_VARIED = _OFF | {
    "speed_cv": 0.1,
    "delay_cv": 0.15,
    "via_sd": 0.02,
    "lateral_sd": 0.02,
    "hesitation": 0.3,
}

VARIANTS: dict[str, dict[str, float]] = {
    "fixed": dict(_OFF),
    "varied": dict(_VARIED),
    "doubled": _VARIED | {name: 2 * _VARIED[name] for name in SPREADS},
    "practice": _VARIED | {"practice_gain": 0.3},
    "fatigue": _VARIED | {"fatigue_onset": 40.0, "fatigue_rate": 0.005},
}
"""Named participant variants: every spread, practice and fatigue setting, absolute.

``fixed`` is the participant without any of them (every protocol that names
none); ``varied`` the spreads of ``protocols/paper.yaml``; ``doubled`` those
spreads twice over; ``practice`` adds a first trial of a task 30 % slower
(``practice_gain`` 0.3, ninth trial 10 %); ``fatigue`` adds 0.5 % per trial after
the session's 40th (a 72-trial session ends 16 % slower). ``sari sweep --vary
variation=fixed,varied`` sweeps them (:mod:`study.studies.grid`)."""


@dataclass(frozen=True)
class TrialDraw:
    """One trial's own values of a simulated participant.

    Attributes:
        speed: Cruise deflection in (0, 1] (after practice, fatigue and the stop).
        delay: Reaction delay [s].
        via_height: Via-point height of the arc style above the path's higher
            end, or descent height of the cautious style above the target [m].
        lateral: Sideways offset of the via point, horizontal and perpendicular
            to the start-to-target line [m].
        hesitation: Extra wait before the first input [s].
        time_factor: Practice and fatigue's factor on the time needed (>= 1 when
            both are on, 1 when off).
    """

    speed: float
    delay: float
    via_height: float
    lateral: float
    hesitation: float
    time_factor: float = 1.0


def varies(config: SimulatedConfig) -> bool:
    """Whether any trial-to-trial spread of ``config`` is switched on."""
    return any(getattr(config, name) > 0 for name in SPREADS)


def time_factor(config: SimulatedConfig, task_trial: int, session_trial: int) -> float:
    """Practice and fatigue's factor on the time a trial takes.

    Args:
        config: The participant.
        task_trial: 1-based number of this trial among the participant's trials
            of its task (practice).
        session_trial: 1-based number of this trial in the session (fatigue).

    Returns:
        ``(1 + practice_gain * task_trial ** -practice_rate) * (1 + fatigue_rate
        * max(0, session_trial - fatigue_onset))``; exactly 1 with gain and rate 0.
    """
    practice = 1.0
    if config.practice_gain > 0:
        practice = 1.0 + config.practice_gain * float(task_trial) ** -config.practice_rate
    fatigue = 1.0
    if config.fatigue_rate > 0:
        fatigue = 1.0 + config.fatigue_rate * max(0.0, session_trial - config.fatigue_onset)
    return practice * fatigue


def via_height_of(config: SimulatedConfig, style: str) -> float:
    """The style's own via-point height [m] (``arc_rise`` or ``cautious_height``; 0 for direct)."""
    if style == "arc":
        return config.arc_rise
    if style == "cautious":
        return config.cautious_height
    return 0.0


def draw_trial(
    config: SimulatedConfig,
    style: str,
    rng: np.random.Generator,
    task_trial: int,
    session_trial: int,
) -> TrialDraw:
    """The participant's values for one trial.

    Args:
        config: The participant.
        style: The style it uses for the trial's task.
        rng: The trial's generator; only a child of its seed sequence is used
            (and only when a spread is on), so its own stream is left as it was.
        task_trial: 1-based number of the trial among those of its task.
        session_trial: 1-based number of the trial in the session.
    """
    factor = time_factor(config, task_trial, session_trial)
    speed, delay, height = config.speed, config.delay, via_height_of(config, style)
    lateral = hesitation = 0.0
    if varies(config):
        child = rng.spawn(1)[0]
        z = child.standard_normal(4)
        wait = child.standard_exponential()
        speed = speed * float(np.exp(config.speed_cv * z[0]))
        delay = delay * float(np.exp(config.delay_cv * z[1]))
        if style != "direct":
            height = max(0.0, height + config.via_sd * float(z[2]))
        lateral = config.lateral_sd * float(z[3])
        hesitation = config.hesitation * float(wait)
    if factor != 1.0:
        speed = speed / factor
    return TrialDraw(
        speed=min(1.0, speed),
        delay=delay,
        via_height=height,
        lateral=lateral,
        hesitation=hesitation,
        time_factor=factor,
    )
