"""The trial-to-trial spread of a participant's path (``via_sd``, ``lateral_sd``), with intervals.

A simulated participant heads for its trial's via point and then for the target
(:class:`~study.people.simulated.SimulatedParticipant`): the arc style's via
point lies half way, ``via_height`` above the path's higher end; the cautious
style's lies ``via_height`` above the target; the direct style's lies half way
at the path's height. Every via point is moved ``lateral`` sideways
(horizontal, perpendicular to start-to-target). While it heads for the via
point, each command points from the hand's position it saw (its reaction
delay ago) at the via point, give or take the joystick noise.

So each command of the first leg (a moving mean over 11 steps, which averages
the noise out of the ratio below), drawn from the seen position as a ray,
crosses the vertical plane of the via point (half way for direct and arc, at
the target for cautious) near the via point itself (:func:`path_values`): the
median crossing over the leg's commands is the trial's via point, read from what the
participant did rather than from where the arm went (no arm dynamics, no
corner cutting). Its height above the style's reference is the trial's via
height, its sideways offset the trial's ``lateral``.

From the trials (:func:`fit_path_spread`): ``via_sd`` is the SD of the via
heights about each task's mean (arc and cautious tasks only: the direct style's
height does not vary), ``lateral_sd`` the SD of the sideways offsets about each
task's mean, each less the mean squared standard error of a trial's value,
with the chi-square interval of a normal SD. The via height is cut at 0 (a drawn
height below 0 counts as 0), which narrows its spread a little when the mean
height is within about two SDs of 0; the shipped styles rise 5-12 cm against a
spread of 2 cm.

Only goal tasks are read (a skill's first leg aims at the grasp point, which
the recording does not hold), and the style of each task must be known.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from study.calibrate.estimate import Estimate
from study.calibrate.spread import sd_interval

CLEARANCE = 0.04
"""Commands within this horizontal distance [m] of the via plane are left out (the
participant turns towards the target within 3 cm of the via point)."""

SMOOTH = 5
"""Half width [steps] of the moving mean of the commands the rays follow."""

FORWARD = 0.2
"""Commands whose forward share (along start-to-target) is below this are left out."""


@dataclass(frozen=True)
class PathValues:
    """One trial's path: its via point's height and sideways offset.

    Attributes:
        task: Task name.
        style: The participant's style for the task.
        height: Via height above the style's reference [m] (NaN for direct).
        lateral: Sideways offset of the via point [m].
        height_se: Standard error of ``height`` [m].
        lateral_se: Standard error of ``lateral`` [m].
    """

    task: str
    style: str
    height: float
    lateral: float
    height_se: float
    lateral_se: float


def _sideways(v: np.ndarray) -> np.ndarray:
    norm = math.hypot(float(v[0]), float(v[1]))
    return np.array([-float(v[1]) / norm, float(v[0]) / norm, 0.0])


def _median_se(values: np.ndarray) -> tuple[float, float]:
    """The median of the smoothed crossings, and its standard error from blocks.

    Neighbouring smoothed values share their commands, so the error is read
    from the means of consecutive blocks of one smoothing width (about
    independent): their SD over the square root of their number.
    """
    width = 2 * SMOOTH + 1
    blocks = [values[i : i + width].mean() for i in range(0, len(values) - width + 1, width)]
    if len(blocks) < 2:
        return float(np.median(values)), float("inf")
    return float(np.median(values)), float(np.std(blocks, ddof=1)) / math.sqrt(len(blocks))


def path_values(
    ee: np.ndarray, u: np.ndarray, target: np.ndarray, task: str, style: str, lag: int
) -> PathValues:
    """The via point of one trial from its hand positions ``ee`` and commands ``u`` (n, 3).

    Args:
        ee: Hand positions at each step [m]; the first is the start.
        u: Joystick commands at each step.
        target: The task's target [m].
        task: Task name.
        style: The participant's style for the task.
        lag: The participant's reaction delay in whole control steps (the
            command of step ``t`` is aimed from ``ee[t - lag]``).

    Raises:
        ValueError: If no command of the first leg can be read.
    """
    start = ee[0]
    ahead = target - start
    reach = math.hypot(float(ahead[0]), float(ahead[1]))
    forward = np.array([ahead[0] / reach, ahead[1] / reach, 0.0])
    side = _sideways(ahead)
    plane = reach if style == "cautious" else 0.5 * reach
    steps = np.arange(len(u))
    seen = ee[np.clip(steps - lag, 0, None)]
    along = (seen - start) @ forward
    size = np.linalg.norm(u, axis=1)
    keep = (size > 0) & (steps >= lag) & (along < plane - CLEARANCE)
    keep &= u @ forward > FORWARD * size
    # the first leg only: up to the first step that reached the plane
    passed = np.flatnonzero(along >= plane - CLEARANCE)
    if len(passed):
        keep &= steps < passed[0]
    if not keep.any():
        raise ValueError(f"a {task} trial has no command of its first leg")
    # a ray's crossing divides by its forward push: the noise of one command would bias it
    # (a ratio), so the rays follow the moving mean of the commands (the noise averaged out)
    kernel = np.ones(2 * SMOOTH + 1)
    smooth = np.stack([np.convolve(u[:, i], kernel, mode="same") for i in range(3)], axis=1)

    def crossings(commands: np.ndarray) -> np.ndarray:
        ahead = commands[keep] @ forward
        return seen[keep] + ((plane - along[keep]) / ahead)[:, None] * commands[keep]

    points = crossings(smooth)
    base = target[2] if style == "cautious" else max(float(start[2]), float(target[2]))
    lateral, lateral_se = _median_se((points - start) @ side)
    height, height_se = float("nan"), float("nan")
    if style != "direct":
        height, height_se = _median_se(points[:, 2] - base)
    return PathValues(task, style, height, lateral, height_se, lateral_se)


def _centred(values: Sequence[PathValues], attr: str) -> tuple[float, int, float]:
    """Sum of squares about each task's mean, its degrees of freedom, mean squared SE."""
    ss, df, se2 = 0.0, 0, []
    for task in sorted({v.task for v in values}):
        mine = [v for v in values if v.task == task]
        x = np.array([getattr(v, attr) for v in mine])
        if len(x) < 2:
            continue
        ss += float(np.sum((x - x.mean()) ** 2))
        df += len(x) - 1
        se2 += [getattr(v, f"{attr}_se") ** 2 for v in mine]
    return ss, df, float(np.mean(se2)) if se2 else 0.0


def fit_path_spread(values: Sequence[PathValues]) -> dict[str, Estimate]:
    """``via_sd`` and ``lateral_sd`` from one participant's trials (:func:`path_values`).

    A parameter is left out when fewer than two trials of one task carry it
    (``via_sd`` needs arc or cautious tasks).
    """
    raised = [v for v in values if v.style != "direct"]
    parts = (
        ("lateral_sd", values, "lateral", "the via point's sideways offset about each task's mean"),
        ("via_sd", raised, "height", "the via height about each arc or cautious task's mean"),
    )
    out = {}
    for name, trials, attr, what in parts:
        ss, df, shift = _centred(trials, attr)
        if df >= 1:
            out[name] = sd_interval(name, ss, df, shift, f"SD of {what}, less its reading error")
    return out
