"""The paper's three simulation experiments (Fig. 6-9) and the scripted reach, one file each.

- :mod:`~study.experiments.recognition` (Fig. 6): three goals, 3 or 5 demonstrations each;
  the participant leads for 0.5 s of input, then the robot finishes alone (final error
  after 8 s, learned assistant vs. DAgger).
- :mod:`~study.experiments.returning` (Fig. 7): the glass lifted, seen 5 times, the
  participant pushing throughout (beta over time, learned assistant vs. DropoutDAgger).
- :mod:`~study.experiments.new_tasks` (Fig. 8, 9): the drawer seen 5 times, the soup can
  never, alternating at several noise levels (effort and success vs. No Assist).
- :mod:`~study.experiments.suite`: :func:`run_experiment` over independent seeds, each
  in its own spawned worker, and :func:`check_claims`.
- :mod:`~study.experiments.common`: the scripted participants and learner settings.
- :mod:`~study.experiments.reach`: the scripted reach through the safety filter (``sari reach``).
"""
