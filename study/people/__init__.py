"""The simulated participant: its parameters, its config, its behaviour, calibrated people.

- :mod:`~study.people.parameter` and :mod:`~study.people.table`: the one table of the
  participant's parameters (default, valid values, unit, meaning, plausible range,
  calibration search range, population clip range, recovery draw range, why the default).
- :mod:`~study.people.config`: :class:`SimulatedConfig`, its fields and checks read from
  the table.
- :mod:`~study.people.simulated`: :class:`SimulatedParticipant`, the person at the joystick.
- :mod:`~study.people.variation`: what it draws before each trial (spread, practice, fatigue).
- :mod:`~study.people.files` and :mod:`~study.people.population`: calibration files (their
  twins) and the population fitted over them, which protocols read.

The layer sits below :mod:`study.protocol` (which reads the table and the files) and
:mod:`study.calibrate` (which fits the parameters), above :mod:`study.trial` (tasks,
interface, the trial loop).
"""
