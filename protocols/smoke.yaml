# A tiny run through every phase of the paper's protocol (protocols/paper.yaml):
# two simulated participants, one or two trials per task. A full run should
# take well under two minutes; it is what `make demo` and the CI smoke test run.

study: smoke
version: "1"
seed: 0

participants:
  simulated:
    count: 2
    style_pool: [direct, arc]   # drawn per participant from their seed
    sigma: 0.1

phases:
  - name: known_demos           # demonstrations and No Assist reference
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 1

  - name: known                 # Bayes vs. learned assistant, counterbalanced
    requires: [known_demos]
    tasks: [notepad, tape]
    conditions: [bayes, sari]
    known_goals: [notepad, tape]
    trials_per_task: 1

  - name: learn                 # new goal and skill; retrained every 2 trials
    requires: [known]
    tasks: [cup, drawer]
    conditions: [sari, noassist]
    counterbalance: false
    trials_per_task: 2
    retrain_every: 2
    data_scope: all

  - name: revisit               # the first tasks with the final models
    requires: [learn]
    tasks: [notepad, tape]
    conditions: [noassist, sari_task, sari_all]
    trials_per_task: 1

survey:
  scales: {recognize: 1, replicate: 1, return: 1, improve: 1, prefer: 1}
  synthetic: true

# The registered analysis plan (DESIGN.md §7), fixed before any data exist. Its
# sha256 is stored with every run (meta.json: plan_sha256) and printed in the
# report; `sari report RUN --plan other.yaml` re-analyses with another plan and
# the report marks that as a deviation. Effort: lower is better. Every test runs
# on participant means; the other test than the pre-specified one is reported as
# a sensitivity analysis, as are the other margins in `sensitivity`. Verdicts:
# supported, not supported, not evaluable (fewer complete participants than
# min_complete, a model that did not converge, data missing), not evidence
# (synthetic answers). Margins (analysis/plan/model.py Margin): `share` of the
# reference's benefit over No Assist that may be lost; `ratio` of the means.
analysis:
  hypotheses:
    H1:
      rule: noninferiority              # new no worse than reference, both below No Assist
      phase: known
      noassist_phase: known_demos
      conditions: {new: sari, reference: bayes, noassist: noassist}
      dv: effort
      test: t
      sidedness: one-sided
      alpha: 0.025                      # one-sided, i.e. a 95 % confidence interval
      correction: holm
      margin:
        kind: share
        value: 0.2
        reason: >-
          the paper claims Ours performs similarly to Bayes: Ours must keep at least 80 % of
          the effort Bayes saves over No Assist; a share of the reference's benefit scales
          with how much help there is to lose, a fixed number of effort units does not
      sensitivity: [0.1, 0.3, 0.5]
      magnitude:
        min_reduction: 0.0
        reason: the claim is parity with Bayes; below No Assist is its premise
      min_complete:
        n: 6
        reason: >-
          the smoke study checks the pipeline with 2 participants: too few by design, so
          every hypothesis reads not evaluable
    H2:
      rule: learning                    # no harm on round 1, improvement, round 3 below No Assist
      phase: learn
      noassist_phase: learn
      conditions: {new: sari, noassist: noassist}
      dv: effort
      test: t
      sidedness: one-sided
      alpha: 0.025
      correction: holm
      margin:
        kind: ratio
        value: 1.2
        reason: >-
          on the first encounter with a new task the robot should return control: round 1
          may cost at most 20 % more effort than No Assist
      sensitivity: [1.1, 1.3, 1.5]
      magnitude:
        min_reduction: 0.2
        reason: >-
          the paper claims meaningful assistance after retraining: round 3 must need at
          least 20 % less effort than No Assist (estimated ratio of means)
      min_complete:
        n: 6
        reason: >-
          the smoke study checks the pipeline with 2 participants: too few by design, so
          every hypothesis reads not evaluable
      trend: slopes                     # per-participant least-squares slopes; or random_slope
      rounds: {size: 1, count: 2}
    H3:
      rule: noninferiority
      phase: revisit
      noassist_phase: revisit
      conditions: {new: sari_all, reference: sari_task, noassist: noassist}
      dv: effort
      test: t
      sidedness: one-sided
      alpha: 0.025
      correction: holm
      margin:
        kind: ratio
        value: 1.2
        reason: >-
          both assistants leave little effort to the participant, so a share of the benefit
          over No Assist would allow large relative increases: Ours (all) may need at most
          20 % more effort than Ours (task)
      sensitivity: [1.1, 1.5, 2.0]
      magnitude:
        min_reduction: 0.0
        reason: the claim is parity of the two models; below No Assist is its premise
      min_complete:
        n: 6
        reason: >-
          the smoke study checks the pipeline with 2 participants: too few by design, so
          every hypothesis reads not evaluable
    Likert:
      rule: likert                      # every scale above the neutral point
      test: wilcoxon
      sidedness: one-sided
      alpha: 0.025
      correction: holm
      min_complete:
        n: 6
        reason: >-
          the smoke study checks the pipeline with 2 participants: too few by design, so
          every hypothesis reads not evaluable
      neutral: 4.0
