"""The trial-to-trial spread of a participant, from its No Assist recordings, with intervals.

Each No Assist trial gives three of its own values, read off the recorded
joystick commands with the participant model's timing rules
(:class:`~study.people.simulated.SimulatedParticipant`):

- **reaction delay**: after a probe (letting go to watch the robot) the model
  waits until more than its delay has passed, then ``m`` steps of ``patience``
  with a robot that does not move on its own, so every probe's idle run lasts
  ``floor(delay / dt) + m`` steps; the trial's delay is the midpoint
  ``(G - m + 1/2) dt`` of its most common idle run ``G`` (runs of fewer than
  three steps are inputs that fell in the deadband, the last run is the end);
- **start**: the first input comes at step ``ceil((delay + hesitation) / dt)``,
  so the trial's start is ``(F - 1/2) dt`` for first active step ``F`` and its
  hesitation is the start minus its delay;
- **cruise level**: the median of the commands projected on their local
  direction at the trial's top speed (:func:`cruise_level`): the cruise
  deflection, the noise averaged out.

From the trials (:func:`fit_spread`):

- ``speed_cv``: the SD of the log cruise level about each task's mean (the style,
  hence the level, is the participant's per task), less the mean squared standard
  error of a trial's level, with the chi-square interval of a normal SD on
  ``n - tasks`` degrees of freedom treated the same way;
- ``delay_cv``: the SD of the log delays, less the rounding to steps (variance
  ``dt^2 / 12`` over the squared mean delay), with the chi-square interval treated
  the same way, its upper end at least ``dt / (2 * mean delay)`` (delays that all
  fall in one step read as no spread, though they may spread up to half a step);
- ``hesitation``: the mean per-trial hesitation with the exact interval of an
  exponential mean (``2 n mean / chi2(2 n)``), widened by half a control step
  (the values are read to within a step).

The estimates assume the participant's ``patience`` (which fixes ``m``) and
style are known, e.g. from :func:`~study.calibrate.fit.calibrate`; they assume
no practice or fatigue trend (a trend would count as spread). A participant at
full deflection (cruise level at the joystick's stop) cannot show its speed
spread upwards: ``speed_cv`` is then reported as not identifiable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from study.calibrate.estimate import Estimate
from study.people.simulated import CONTROL_DT

SHORT_RUN = 3
"""Idle runs shorter than this many steps are deadband drops, not probes."""

STOP_LEVEL = 0.95
"""Cruise levels above this share of full deflection are at the joystick's stop."""


@dataclass(frozen=True)
class TrialValues:
    """One No Assist trial's own values.

    Attributes:
        task: Task name.
        delay: Reaction delay [s] (NaN: no probe in the trial).
        start: Time of the first input [s].
        level: Cruise level (:func:`cruise_level`) [full deflection].
        level_se: Standard error of the log cruise level (the noise's share) [1].
    """

    task: str
    delay: float
    start: float
    level: float
    level_se: float = 0.0

    @property
    def hesitation(self) -> float:
        """Start minus delay [s] (NaN without a delay)."""
        return self.start - self.delay


def patience_steps(patience: float) -> int:
    """Steps of disagreement before the model pushes again (its own float accumulation)."""
    waited, steps = 0.0, 0
    while True:
        waited += CONTROL_DT
        steps += 1
        if waited >= patience:
            return steps


def _idle_runs(active: np.ndarray) -> list[int]:
    """Lengths of the idle runs between active steps (not the start, not the end)."""
    runs, current, seen = [], 0, False
    for a in active:
        if a:
            if seen and current:
                runs.append(current)
            seen, current = True, 0
        else:
            current += 1
    return runs


def trial_values(u: np.ndarray, dt: float, task: str, patience: float) -> TrialValues:
    """The values of one No Assist trial from its joystick commands ``u`` (n, 3).

    Raises:
        ValueError: If the trial has no input at all.
    """
    norm = np.linalg.norm(u, axis=1)
    active = norm > 0
    if not active.any():
        raise ValueError(f"a {task} trial without input has no values")
    first = int(np.argmax(active))  # the step index; its observation time is first * dt
    probes = [r for r in _idle_runs(active) if r >= SHORT_RUN]
    delay = float("nan")
    if probes:
        values, counts = np.unique(probes, return_counts=True)
        common = int(values[np.argmax(counts)])
        delay = (common - patience_steps(patience) + 0.5) * dt
    level, se = cruise_level(u)
    return TrialValues(task, delay, (first - 0.5) * dt if first else 0.0, level, se)


def cruise_level(u: np.ndarray, half: int = 5) -> tuple[float, float]:
    """The cruise deflection of a trial's commands ``u`` (n, 3), with the noise averaged out.

    Each command is projected on the direction of the commands around it (a
    moving mean over ``2 * half + 1`` steps, which averages the noise); the level is
    the median projection over the steps whose moving mean is at the trial's top
    speed (at least 0.8 times its 90th percentile).

    Returns:
        The level [full deflection] and the standard error of its log (a median's:
        ``1.2533 * SD / sqrt(n)`` of the projections, over the level).
    """
    kernel = np.ones(2 * half + 1) / (2 * half + 1)
    smooth = np.stack([np.convolve(u[:, i], kernel, mode="same") for i in range(3)], axis=1)
    size = np.linalg.norm(smooth, axis=1)
    active = np.linalg.norm(u, axis=1) > 0
    top = active & (size >= 0.8 * np.quantile(size[active], 0.9))
    along = np.einsum("ij,ij->i", u[top], smooth[top]) / size[top]
    level = float(np.median(along))
    se = 1.2533 * float(np.std(along, ddof=1)) / math.sqrt(len(along)) if len(along) > 1 else 0.0
    return level, se / level


def sd_interval(name: str, ss: float, df: int, shift: float, note: str) -> Estimate:
    """An SD from a sum of squares on ``df`` degrees of freedom, its variance less ``shift``."""
    lo_q, hi_q = stats.chi2.ppf([0.975, 0.025], df)

    def sd(var: float) -> float:
        return math.sqrt(max(0.0, var - shift))

    return Estimate(name, sd(ss / df), sd(ss / lo_q), sd(ss / hi_q), "chi-square", df >= 2, note)


def _exponential_mean(values: Sequence[float], dt: float) -> Estimate:
    """The mean of exponential waits read to within a step: exact chi-square interval, +- dt/2."""
    n = len(values)
    mean = max(0.0, float(np.mean(values)))
    lo_q, hi_q = stats.chi2.ppf([0.975, 0.025], 2 * n)
    return Estimate(
        "hesitation",
        mean,
        max(0.0, 2 * n * mean / lo_q - dt / 2),
        2 * n * mean / hi_q + dt / 2,
        "exponential chi-square",
        True,
        "mean start minus delay; the interval widened by half a control step (the resolution)",
    )


def fit_spread(
    values: Sequence[TrialValues], dt: float, *, at_stop: bool | None = None
) -> dict[str, Estimate]:
    """``speed_cv``, ``delay_cv`` and ``hesitation`` from one participant's trials.

    Args:
        values: The participant's No Assist trials (:func:`trial_values`).
        dt: Control period [s].
        at_stop: Whether the participant cruises at the joystick's stop (None:
            decided from the levels, :data:`STOP_LEVEL`).
    """
    levels = np.log([v.level for v in values])
    tasks = sorted({v.task for v in values})
    ss_speed = 0.0
    for task in tasks:
        mine = np.array([lv for lv, v in zip(levels, values, strict=True) if v.task == task])
        ss_speed += float(np.sum((mine - mine.mean()) ** 2))
    df_speed = len(values) - len(tasks)
    stop = bool(np.median(np.exp(levels)) > STOP_LEVEL) if at_stop is None else at_stop
    out = {}
    if df_speed >= 1:
        noise = float(np.mean([v.level_se**2 for v in values]))
        est = sd_interval(
            "speed_cv", ss_speed, df_speed, noise,
            "SD of the log cruise level, less the noise's share of each trial's",
        )  # fmt: skip
        if stop:
            note = "at the joystick's stop: the speed cannot vary upwards"
            est = Estimate(est.name, est.value, est.low, est.high, est.method, False, note)
        out["speed_cv"] = est
    timed = [v for v in values if not math.isnan(v.delay) and v.delay > 0]
    if len(timed) >= 2:
        logs = np.log([v.delay for v in timed])
        mean_delay = float(np.mean([v.delay for v in timed]))
        est = sd_interval(
            "delay_cv",
            float(np.sum((logs - logs.mean()) ** 2)),
            len(timed) - 1,
            dt * dt / 12.0 / mean_delay**2,
            "SD of the log delay, less the rounding to control steps; the upper end at least "
            "half a step (a spread within one step is not seen)",
        )
        # delays read to one step: a spread inside one step (SD at most dt/2) can read as 0
        floor = dt / (2.0 * mean_delay)
        out["delay_cv"] = Estimate(
            est.name, est.value, est.low, max(est.high, floor), est.method, est.identifiable,
            est.note,
        )  # fmt: skip
        out["hesitation"] = _exponential_mean([v.hesitation for v in timed], dt)
    return out
