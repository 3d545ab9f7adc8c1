# The known-goal part of the paper's study (protocols/paper.yaml, phases 1a-1b)
# cut down for planning examples: `sari power --simulate` and `sari sweep` run
# many whole simulated studies of it (README: Planning a study). One trial per
# task and condition keeps a participant to 6 trials and one model fit; H1 is
# registered as in paper.yaml except for its minimum of complete participants.

study: plan_known
version: "1"
seed: 0

interface:
  max_speed: 0.15

participants:
  simulated:
    count: 10
    style_pool: [direct, arc, cautious]
    sigma: 0.1
    deadband: 0.05
    delay: 0.2
    agree_cos: 0.8
    agree_speed: 0.5
    probe_after: 0.6
    probe_backoff: 2.0
    probe_max: 4.0
    patience: 0.1
    impatience: 1.5
    trust_rate: 0.0
    trust_max: 0.6

counterbalance: true

phases:
  - name: known_demos           # demonstrations and the No Assist reference
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 1
    order: alternating

  - name: known                 # Bayes vs. the learned assistant, counterbalanced
    requires: [known_demos]
    tasks: [notepad, tape]
    conditions: [bayes, sari]
    known_goals: [notepad, tape]
    trials_per_task: 1
    order: alternating
    retrain_every: 0
    data_scope: all

analysis:
  hypotheses:
    H1:
      rule: noninferiority
      phase: known
      noassist_phase: known_demos
      conditions: {new: sari, reference: bayes, noassist: noassist}
      dv: effort
      test: t
      sidedness: one-sided
      alpha: 0.025
      correction: holm
      margin:
        kind: share
        value: 0.2
        reason: >-
          as paper.yaml: Ours must keep at least 80 % of the effort Bayes saves over No Assist
      sensitivity: [0.1, 0.3, 0.5]
      magnitude:
        min_reduction: 0.0
        reason: the claim is parity with Bayes; below No Assist is its premise
      min_complete:
        n: 4
        reason: >-
          a planning example: the power curve starts at 4 participants, so the floor of
          paper.yaml (8) is left to the curve to justify
