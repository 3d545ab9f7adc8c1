"""Recovery of the trial-to-trial spread: simulated people with known spreads, fitted back.

:func:`spread_recovery` draws ``n`` participants with a seeded generator
(:func:`draw_spread_truth`: speed, delay, noise, a style per task and the five
spreads), runs each through ``trials`` No Assist trials of every task of
:data:`TASKS` (each trial's generator from the seed, the participant and the
trial), reads every trial's values (:func:`~study.calibrate.spread.trial_values`,
with the participant's own ``patience``; :func:`~study.calibrate.path_spread.path_values`,
aimed from the position seen the trial's read delay ago), fits the spreads
(:func:`~study.calibrate.spread.fit_spread`,
:func:`~study.calibrate.path_spread.fit_path_spread`) and counts how often the
95 % intervals hold the truth (:func:`~study.calibrate.coverage.coverage_test`).

Run it as ``python -m study.calibrate.spread_recovery N TRIALS SEED OUT.csv``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from study.calibrate.coverage import coverage_test
from study.calibrate.path_spread import fit_path_spread, path_values
from study.calibrate.spread import fit_spread, trial_values
from study.people.config import SimulatedConfig

TASKS = ("notepad", "tape")
"""Tasks of the recovery trials."""

SPREAD_DRAWS: dict[str, tuple[float, float]] = {
    "speed": (0.4, 0.7),
    "delay": (0.12, 0.3),
    "sigma": (0.05, 0.15),
    "speed_cv": (0.0, 0.2),
    "delay_cv": (0.0, 0.3),
    "hesitation": (0.0, 0.6),
}
"""Ranges the truths are drawn from (uniform); speeds stay below the joystick's stop."""

PATH_DRAWS: dict[str, tuple[float, float]] = {"via_sd": (0.0, 0.04), "lateral_sd": (0.0, 0.04)}
"""Ranges of the path spreads (drawn after the styles)."""

FITTED = ("speed_cv", "delay_cv", "hesitation", "via_sd", "lateral_sd")
"""The parameters recovered."""


def draw_spread_truth(rng: np.random.Generator) -> SimulatedConfig:
    """A participant with known spreads, speed, delay, noise and a style per task."""
    values: dict[str, Any] = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in SPREAD_DRAWS.items()}
    styles = ("direct", "arc", "cautious")
    values["styles"] = {t: styles[int(rng.integers(len(styles)))] for t in TASKS}
    values.update({k: float(rng.uniform(lo, hi)) for k, (lo, hi) in PATH_DRAWS.items()})
    return SimulatedConfig(**values)


def spread_recovery(n: int, trials: int, seed: int) -> pd.DataFrame:
    """One row per participant and fitted parameter: truth, estimate, interval, covered."""
    from assist.base import NoAssist
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.people.simulated import SimulatedParticipant
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task

    rng = np.random.default_rng([seed, 27])
    rows = []
    with Scene() as scene:
        for i in range(n):
            truth = draw_spread_truth(rng)
            person = SimulatedParticipant(truth)
            values, paths = [], []
            for k in range(trials * len(TASKS)):
                task = TASKS[k % len(TASKS)]
                trial_rng = np.random.default_rng(np.random.SeedSequence([seed, i, k]))
                result = run_trial(
                    scene, get_task(task), person, NoAssist(), SafetyFilter(), rng=trial_rng
                )
                values.append(trial_values(result.steps["u_h"], result.dt, task, truth.patience))
                paths.append((result, task))
            read = [v.delay for v in values if np.isfinite(v.delay)]
            fallback = float(np.median(read)) if read else 0.0
            path = []
            for (result, task), value in zip(paths, values, strict=True):
                delay = value.delay if np.isfinite(value.delay) else fallback
                path.append(
                    path_values(
                        result.steps["ee"],
                        result.steps["u_h"],
                        result.target,
                        task,
                        truth.style_for(task),
                        int(max(0.0, delay) // result.dt),
                    )  # fmt: skip
                )
            fits = {**fit_spread(values, result.dt), **fit_path_spread(path)}
            for name, est in fits.items():
                true = float(getattr(truth, name))
                rows.append(
                    {
                        "participant": i,
                        "parameter": name,
                        "truth": true,
                        "estimate": est.value,
                        "low": est.low,
                        "high": est.high,
                        "identifiable": est.identifiable,
                        "covered": est.covers(true),
                    }
                )
    return pd.DataFrame(rows)


def coverage_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per parameter and over all (``all``): identified intervals, coverage and its test."""
    out = []
    ident = table[table["identifiable"]]
    for name, part in [*ident.groupby("parameter"), ("all", ident)]:
        test = coverage_test(int(part["covered"].sum()), len(part))
        err = (part["estimate"] - part["truth"]).abs().median()
        out.append({"parameter": name, "n": len(part), **test, "median_abs_error": float(err)})
    return pd.DataFrame(out)


def main(argv: list[str] | None = None) -> None:
    """``N TRIALS SEED OUT.csv``: run the recovery, write the rows, print the coverage."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 4:
        raise SystemExit("usage: python -m study.calibrate.spread_recovery N TRIALS SEED OUT.csv")
    n, trials, seed, out = int(args[0]), int(args[1]), int(args[2]), Path(args[3])
    table = spread_recovery(n, trials, seed)
    table.to_csv(out, index=False)
    print(coverage_summary(table).to_string(index=False))


if __name__ == "__main__":
    main()
