"""The paper's three simulation experiments (Fig. 6-9), their statistics, tuning, the reach.

- :mod:`~study.experiments.recognition` (Fig. 6): three goals, 3 or 5 demonstrations each
  ending at the goal; the participant leads for 0.5 s of input, then the robot finishes
  alone (final distance, learned assistant vs. DAgger with the same recipe).
- :mod:`~study.experiments.returning` (Fig. 7): the glass seen 5 times, shared control
  with test-time deviations; the discriminator vs. MC dropout of the same encoder-decoder,
  each calibrated to trust the same share of unseen steps (beta, ROC, AUC).
- :mod:`~study.experiments.new_tasks` (Fig. 8, 9): the drawer seen 5 times and the soup
  can never; alternating (Fig. 8), the noise sweep on the drawer (Fig. 9), the new task
  at every noise level apart (extension).
- :mod:`~study.experiments.return_new`: round 1 of the learn phase of a cut-down
  paper protocol, the learned assistant under named config variants against No Assist
  (``python -m study.experiments.return_new VARIANT --seed 20``; tuning seeds 20-29).
- :mod:`~study.experiments.claims`: every claim's paired t-test and 95 % CI over seeds.
- :mod:`~study.experiments.suite`: :func:`run_experiment` on the evaluation seeds.
- :mod:`~study.experiments.tune`: ``sari tune``, the equal search budget on tuning seeds.
- :mod:`~study.experiments.seeds`: tuning and evaluation seeds, one worker per seed.
- :mod:`~study.experiments.scripted`: scripted people and assistants, recorded demonstrations.
- :mod:`~study.experiments.learner_settings`: the learners' training settings per seed.
- :mod:`~study.experiments.reach`: the scripted reach through the safety filter (``sari reach``).
"""
