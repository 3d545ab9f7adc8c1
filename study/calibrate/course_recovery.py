"""Recovery of practice and fatigue: simulated people who learn and tire, fitted back.

:func:`course_recovery` draws ``groups`` sets of practice and fatigue truths
(:data:`COURSE_DRAWS`); each set is shared by ``size`` participants with their
own speed, delay, noise, spread and a style per task (as a protocol's values
are shared by its participants). Each participant does a session of
``trials`` No Assist trials alternating the tasks of
:data:`~study.calibrate.spread_recovery.TASKS`; every trial's cruise level is
read (:func:`~study.calibrate.spread.cruise_level`) and the course is fitted
(:func:`~study.calibrate.course.fit_course`) twice: per participant, and per
group (every participant's tasks their own levels, the four parameters
shared). The rows say whether each 95 % interval holds the truth.

Run it as ``python -m study.calibrate.course_recovery GROUPS SIZE TRIALS SEED OUT.csv``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from study.calibrate.course import CourseTrial, course_trials, fit_course
from study.calibrate.spread import cruise_level
from study.calibrate.spread_recovery import SPREAD_DRAWS, TASKS, coverage_summary
from study.people.config import SimulatedConfig

COURSE_DRAWS: dict[str, tuple[float, float]] = {
    "practice_gain": (0.1, 0.5),
    "practice_rate": (0.3, 1.0),
    "fatigue_onset": (5.0, 20.0),
    "fatigue_rate": (0.002, 0.01),
}
"""Ranges the shared truths are drawn from (uniform)."""


def _person(rng: np.random.Generator, course: dict[str, float]) -> SimulatedConfig:
    values: dict[str, Any] = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in SPREAD_DRAWS.items()}
    styles = ("direct", "arc", "cautious")
    values["styles"] = {t: styles[int(rng.integers(len(styles)))] for t in TASKS}
    values.update(course)
    return SimulatedConfig(via_sd=0.02, lateral_sd=0.02, **values)


def _rows(fits: dict, truth: dict[str, float], scope: str, unit: int) -> list[dict[str, Any]]:
    return [
        {
            "scope": scope,
            "participant": unit,
            "parameter": name,
            "truth": truth[name],
            "estimate": est.value,
            "low": est.low,
            "high": est.high,
            "identifiable": est.identifiable,
            "covered": est.covers(truth[name]),
        }
        for name, est in fits.items()
    ]


def course_recovery(groups: int, size: int, trials: int, seed: int) -> pd.DataFrame:
    """One row per fit (``scope`` participant or group) and parameter."""
    from assist.base import NoAssist
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.people.simulated import SimulatedParticipant
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task

    rng = np.random.default_rng([seed, 2701])
    rows: list[dict[str, Any]] = []
    with Scene() as scene:
        for g in range(groups):
            truth = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in COURSE_DRAWS.items()}
            pooled: list[CourseTrial] = []
            for m in range(size):
                person = SimulatedParticipant(_person(rng, truth))
                tasks, levels = [], []
                for k in range(trials):
                    task = TASKS[k % len(TASKS)]
                    trial_rng = np.random.default_rng(np.random.SeedSequence([seed, g, m, k]))
                    result = run_trial(
                        scene, get_task(task), person, NoAssist(), SafetyFilter(), rng=trial_rng
                    )
                    tasks.append(task)
                    levels.append(cruise_level(result.steps["u_h"])[0])
                mine = course_trials(tasks, levels)
                rows += _rows(fit_course(mine), truth, "participant", g * size + m)
                pooled += [
                    CourseTrial(f"{m}:{t.task}", t.level, t.task_trial, t.session_trial)
                    for t in mine
                ]
            rows += _rows(fit_course(pooled), truth, "group", g)
    return pd.DataFrame(rows)


def main(argv: list[str] | None = None) -> None:
    """``GROUPS SIZE TRIALS SEED OUT.csv``: run the recovery, write the rows, print coverage."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 5:
        raise SystemExit(
            "usage: python -m study.calibrate.course_recovery GROUPS SIZE TRIALS SEED OUT.csv"
        )
    groups, size, trials, seed = (int(a) for a in args[:4])
    table = course_recovery(groups, size, trials, seed)
    table.to_csv(Path(args[4]), index=False)
    for scope, part in table.groupby("scope"):
        print(f"{scope} fits: identified intervals")
        print(coverage_summary(part).to_string(index=False))
        every = coverage_summary(part.assign(identifiable=True))
        print(f"{scope} fits: every interval")
        print(every.to_string(index=False))


if __name__ == "__main__":
    main()
