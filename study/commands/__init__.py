"""The ``sari`` commands, grouped by what they touch: each one's arguments beside its handler.

- :mod:`~study.commands.sim`: ``render``, ``reach``, ``trial`` (the scene and one trial).
- :mod:`~study.commands.study`: ``validate``, ``run``, ``resume``, ``session``, ``demo``,
  ``report``, ``power`` (protocols, runs and their analysis).
- :mod:`~study.commands.bench`: ``bench``, ``experiment``.
- :mod:`~study.commands.tune`: ``tune`` (hyperparameter search on the tuning seeds).
- :mod:`~study.commands.calibrate`: ``calibrate`` (participants fitted to recordings, recovery).
- :mod:`~study.commands.studies`: ``power`` (``--simulate``; a run's goes to ``study``),
  ``sweep`` (studies of studies).

Each module lists its commands as :class:`~study.commands.command_spec.Command` values (name,
help line, the function adding its arguments, the handler); :mod:`study.cli` registers
them. Each handler takes the parsed arguments and returns the exit status.
"""
