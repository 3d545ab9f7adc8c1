"""Calibrating simulated participants to recorded people.

- :mod:`~study.calibrate.streams`: recorded trials as the observations decided from.
- :mod:`~study.calibrate.intended`: the model's intended deflection along a recording.
- :mod:`~study.calibrate.motor`: noise, speed, gain, delay, style, deadband by likelihood.
- :mod:`~study.calibrate.machine`: the intervention rule as a state machine on a recording.
- :mod:`~study.calibrate.rule`: the intervention rule fitted by replay.
- :mod:`~study.calibrate.nuisance`: the rule's intervals widened by the motor parameters'.
- :mod:`~study.calibrate.goodness`: recorded vs. simulated No Assist trials.
- :mod:`~study.calibrate.spread`: the trial-to-trial spread from the No Assist trials.
- :mod:`~study.calibrate.spread_recovery`: its recovery on people with known spreads.
- :mod:`~study.calibrate.estimate`: one parameter's estimate and interval.
- :mod:`~study.calibrate.profile`: profile-likelihood intervals.
- :mod:`~study.calibrate.coverage`: interval coverage decided by exact binomial statistics.
- :mod:`~study.calibrate.fit`: one participant's calibration document.
- :mod:`~study.people.files`: calibration files and the twin they describe.
- :mod:`~study.people.population`: a population over calibrated people, and draws from it.
- :mod:`~study.calibrate.recovery`: parameter recovery on simulated people with known settings.
- :mod:`~study.calibrate.recovery_report`: its tables and figure.

The package itself exports only what a protocol needs (files, twins,
populations); the fitting is :func:`study.calibrate.fit.calibrate`.
"""

from __future__ import annotations

from study.calibrate.estimate import Estimate
from study.people.files import (
    FORMAT,
    CalibrationFileError,
    read_calibration,
    twin_config,
    write_calibration,
)
from study.people.population import Population, fit_population

__all__ = [
    "FORMAT",
    "CalibrationFileError",
    "Estimate",
    "Population",
    "fit_population",
    "read_calibration",
    "twin_config",
    "write_calibration",
]
