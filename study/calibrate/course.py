"""Practice and fatigue from the course of a participant's cruise levels, with intervals.

A simulated participant's time factor (:func:`study.people.variation.time_factor`)
divides its cruise deflection: trial ``k`` of a task, trial ``j`` of the session,

    log level = a_task - log(1 + g k^-r) - log(1 + f max(0, j - c)) + e,

with ``g`` the practice gain, ``r`` its rate, ``c`` the fatigue onset, ``f`` the
fatigue rate, ``a_task`` the task's own log level (the style sets it) and ``e``
the trial's spread (``speed_cv``, normal on the log, plus the reading noise).
:func:`fit_course` fits the model by least squares over a grid of the four
(every task's level profiled out in closed form, so the whole grid costs a few
matrix products) and gives each parameter the profile interval of the F test,
``RSS(theta) <= RSS_min (1 + F(0.95; 1, n - p) / (n - p))``, widened by one grid
step to either side.

What the levels can show: ``g`` against the task's level only through the
curve's fall over a task's trials, ``r`` only when ``g`` is clearly above 0,
``f`` from the trials after the onset, ``c`` only when ``f`` is clearly above 0.
A parameter whose interval spans its whole grid is reported not identifiable.
A participant at the joystick's stop has its level capped (practice and
fatigue then show only as far as they pull the level under the stop): it is
not fitted here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from study.calibrate.estimate import Estimate

GRIDS: dict[str, np.ndarray] = {
    "practice_gain": 2.0 * (np.arange(61) / 60) ** 2,
    "practice_rate": np.linspace(0.0, 2.0, 41),
    "fatigue_rate": 0.1 * (np.arange(61) / 60) ** 2,
}
"""Grid of each parameter (denser near 0, where the shipped values lie); the onset's
grid is every whole trial of the session (:func:`fit_course`)."""

CHUNK = 128
"""Rows of the (gain, rate) grid handled at once."""


@dataclass(frozen=True)
class CourseTrial:
    """One trial's cruise level and place in the session.

    Attributes:
        task: Task name.
        level: Cruise level [full deflection]
            (:func:`~study.calibrate.spread.cruise_level`).
        task_trial: 1-based number among the participant's trials of the task.
        session_trial: 1-based number in the session.
    """

    task: str
    level: float
    task_trial: int
    session_trial: int


def _interval(name: str, grid: np.ndarray, profile: np.ndarray, limit: float) -> Estimate:
    inside = np.flatnonzero(profile <= limit)
    best = int(np.argmin(profile))
    lo, hi = max(0, int(inside[0]) - 1), min(len(grid) - 1, int(inside[-1]) + 1)
    identifiable = not (lo == 0 and hi == len(grid) - 1)
    note = "profile F interval on the grid, one step wider"
    if not identifiable:
        note = "the interval spans the whole grid: the levels do not pin it down"
    return Estimate(
        name, float(grid[best]), float(grid[lo]), float(grid[hi]), "profile F", identifiable, note
    )


def fit_course(trials: Sequence[CourseTrial], level: float = 0.95) -> dict[str, Estimate]:
    """``practice_gain``, ``practice_rate``, ``fatigue_onset``, ``fatigue_rate`` of one participant.

    Args:
        trials: The participant's trials (any conditions whose levels are read).
        level: Confidence level of the intervals.

    Raises:
        ValueError: With fewer trials than parameters plus two.
    """
    tasks = sorted({t.task for t in trials})
    n, p = len(trials), len(tasks) + 4
    if n < p + 2:
        raise ValueError(f"{n} trials cannot fit {p} parameters of practice and fatigue")
    y = np.log([t.level for t in trials])
    k = np.array([t.task_trial for t in trials], dtype=float)
    j = np.array([t.session_trial for t in trials], dtype=float)
    member = np.array([[t.task == name for t in trials] for name in tasks], dtype=float)
    sizes = member.sum(axis=1)
    gain, rate, frate = GRIDS["practice_gain"], GRIDS["practice_rate"], GRIDS["fatigue_rate"]
    onset = np.arange(0.0, float(j.max()) + 1.0)
    # x = y + P[g, r] + F[c, f]; RSS = sum x^2 - sum_t (sum_{task t} x)^2 / n_t
    practice = np.log1p(gain[:, None, None] * k[None, None, :] ** -rate[None, :, None])
    practice = (y + practice).reshape(-1, n)  # (g r, n), y folded in
    fatigue = np.log1p(frate[None, :, None] * np.maximum(0.0, j - onset[:, None])[:, None, :])
    fatigue = fatigue.reshape(-1, n)  # (c f, n)
    fat_sq = np.sum(fatigue**2, axis=1)
    fat_task = fatigue @ member.T  # (c f, tasks)
    rows = np.empty(len(practice))
    cols = np.full(len(fatigue), np.inf)
    for start in range(0, len(practice), CHUNK):
        part = practice[start : start + CHUNK]
        sums = (part @ member.T)[:, None, :] + fat_task[None, :, :]
        rss = (
            np.sum(part**2, axis=1)[:, None]
            + 2.0 * part @ fatigue.T
            + fat_sq[None, :]
            - np.sum(sums**2 / sizes, axis=2)
        )
        rows[start : start + CHUNK] = rss.min(axis=1)
        cols = np.minimum(cols, rss.min(axis=0))
    by_practice = np.maximum(rows, 0.0).reshape(len(gain), len(rate))
    by_fatigue = np.maximum(cols, 0.0).reshape(len(onset), len(frate))
    best = float(by_practice.min())
    limit = best * (1.0 + stats.f.ppf(level, 1, n - p) / (n - p))
    return {
        "practice_gain": _interval("practice_gain", gain, by_practice.min(axis=1), limit),
        "practice_rate": _interval("practice_rate", rate, by_practice.min(axis=0), limit),
        "fatigue_onset": _interval("fatigue_onset", onset, by_fatigue.min(axis=1), limit),
        "fatigue_rate": _interval("fatigue_rate", frate, by_fatigue.min(axis=0), limit),
    }


def course_trials(tasks: Sequence[str], levels: Sequence[float]) -> list[CourseTrial]:
    """The trials of a session in order: each one's task count and session count."""
    seen: dict[str, int] = {}
    out = []
    for index, (task, value) in enumerate(zip(tasks, levels, strict=True)):
        seen[task] = seen.get(task, 0) + 1
        out.append(CourseTrial(task, float(value), seen[task], index + 1))
    return out
