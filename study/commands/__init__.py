"""The handlers of the ``sari`` commands, grouped by what they touch; :mod:`study.cli` parses.

- :mod:`~study.commands.sim`: ``render``, ``reach``, ``trial`` (the scene and one trial).
- :mod:`~study.commands.study`: ``validate``, ``run``, ``resume``, ``session``, ``demo``,
  ``report``, ``power`` (protocols, runs and their analysis).
- :mod:`~study.commands.bench`: ``bench``, ``experiment``.
- :mod:`~study.commands.tune`: ``tune`` (hyperparameter search on the tuning seeds).
- :mod:`~study.commands.calibrate`: ``calibrate`` (participants fitted to recordings, recovery).
- :mod:`~study.commands.studies`: ``power`` (``--simulate``; a run's goes to ``study``),
  ``sweep`` (studies of studies).

Each handler takes the parsed arguments and returns the exit status.
"""
