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
- :mod:`~study.calibrate.recovery`: parameter recovery on simulated people with known settings.
- :mod:`~study.calibrate.recovery_report`: its tables and figure.

The calibration files it writes, the twins they describe and the population over
them are the participant model's (:mod:`study.people.files`,
:mod:`study.people.population`): protocols read them without the fitter. The
fitting is :func:`study.calibrate.fit.calibrate`; the ranges it searches are the
parameter table's (:data:`study.people.table.PARAMETERS`).
"""
