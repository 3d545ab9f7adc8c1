# The demo study (`make demo`, `sari demo`): the paper's four phases
# (protocols/paper.yaml) with fewer trials per task, for eight simulated
# participants, so that the report's verdicts are evaluated (protocols/smoke.yaml
# has two participants: every hypothesis reads not evaluable). The rules, the
# participants' model and the analysis are the paper protocol's; what differs is
# the number of trials (2 per task and condition in the known phases, 4 per task
# with a refit every 2 in the learn phase, 1 in the revisit) and the plan's
# rounds (2 rounds of 2 trials) and minimum n (6 of the 8). A demo result is a
# small study: read its verdicts as what 8 simulated people show, not as the
# paper protocol's (run protocols/paper.yaml for those).

study: demo
version: "1"
seed: 0

scene: {}

interface:
  max_speed: 0.15     # end-effector speed at full joystick deflection [m/s]

participants:
  simulated:
    count: 8
    style_pool: [direct, arc, cautious]
    sigma: 0.1                        # joystick noise per axis [full deflection]
    deadband: 0.05                    # [full deflection]
    delay: 0.2                        # reaction delay [s]
    agree_cos: 0.8
    agree_speed: 0.5
    probe_after: 0.6                  # [s]
    probe_backoff: 2.0
    probe_max: 4.0                    # [s]
    patience: 0.1                     # [s]
    impatience: 1.5
    trust_rate: 0.0
    trust_max: 0.6
    # No person repeats a movement exactly: each trial draws its own speed, delay,
    # path and start (study/people/variation.py; reasons in docs/participants.md).
    speed_cv: 0.1       # SD of log cruise speed: movement time varies 5-15 % within a person
    delay_cv: 0.15      # SD of log reaction delay: a person's simple RT varies ~10-20 %
    via_sd: 0.02        # via-point height SD [m] (assumed: a couple of cm per repetition)
    lateral_sd: 0.02    # sideways via-point SD [m] (assumed, as via_sd)
    hesitation: 0.3     # mean extra wait before the first input [s] (assumed; exponential)
    # Practice and fatigue stay off here (practice_gain, fatigue_rate: 0): no figure
    # for their size with this interface; `sari sweep` varies them.

counterbalance: true

phases:
  - name: known_demos           # demonstrations and the No Assist reference
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 2
    order: alternating

  - name: known                 # Bayes vs. the learned assistant, counterbalanced (H1)
    requires: [known_demos]
    tasks: [notepad, tape]
    conditions: [bayes, sari]
    known_goals: [notepad, tape]
    trials_per_task: 2
    order: alternating
    retrain_every: 0
    data_scope: all

  - name: learn                 # new goal and skill, refit every 2 trials (H2)
    requires: [known]
    tasks: [cup, drawer]
    conditions: [sari, noassist]
    counterbalance: false
    trials_per_task: 4
    order: blocked
    retrain_every: 2
    data_scope: all

  - name: revisit               # the first tasks with the final models (H3)
    requires: [learn]
    tasks: [notepad, tape]
    conditions: [noassist, sari_task, sari_all]
    trials_per_task: 1
    order: alternating
    retrain_every: 0

survey:
  scales: {recognize: 3, replicate: 3, return: 3, improve: 3, prefer: 3}
  low: 1
  high: 7
  synthetic: true
  responder:          # as protocols/paper.yaml: answers follow what each participant experienced
    model: experience
    bias_sd: 0.5
    noise_sd: 0.7
    effort_gain: 3.0
    conflict_gain: 4.0
    wait_gain: 2.0
    improve_gain: 3.0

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
    H1: &H1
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
      also:
        kind: ratio
        value: 1.5
        reason: >-
          a share of Bayes's benefit is lenient when Bayes helps a lot: at Bayes 0.093 and
          No Assist 0.84 it lets Ours need 0.245, 2.6 times Bayes's effort; Ours must also
          stay below 1.5 times Bayes's effort, which that case fails (0.245 > 0.14)
      magnitude:
        min_reduction: 0.0
        reason: the claim is parity with Bayes; below No Assist is its premise
      success:
        margin: 0.15
        reason: >-
          effort alone rewards an assistant that fails (a failed trial's effort stops at the
          timeout): losing more than 15 percentage points of success is a harm no effort saving
          makes up for; with 60 trials a cell and rates near 0.9 the bound lies about 11 points
          below the observed difference, so a 10-point margin would fail equal rates half the time
      min_complete:
        n: 6
        reason: >-
          the demo runs 8 participants; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
    H2: &H2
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
          least 20 % less effort than No Assist, tested (round 3 - 0.8 No Assist < 0),
          not read off a point estimate
      success:
        margin: 0.15
        reason: >-
          effort alone rewards an assistant that fails (a failed trial's effort stops at the
          timeout): losing more than 15 percentage points of success is a harm no effort saving
          makes up for; with 60 trials a cell and rates near 0.9 the bound lies about 11 points
          below the observed difference, so a 10-point margin would fail equal rates half the time
      min_complete:
        n: 6
        reason: >-
          the demo runs 8 participants; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
      trend: slopes                     # per-participant least-squares slopes; or random_slope
      rounds: {size: 2, count: 2}
    H3: &H3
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
      success:
        margin: 0.15
        reason: >-
          effort alone rewards an assistant that fails (a failed trial's effort stops at the
          timeout): losing more than 15 percentage points of success is a harm no effort saving
          makes up for; with 60 trials a cell and rates near 0.9 the bound lies about 11 points
          below the observed difference, so a 10-point margin would fail equal rates half the time
      min_complete:
        n: 6
        reason: >-
          the demo runs 8 participants; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
    # --- secondary dependent variables: the authors' effort measures -------------
    # Registered with the plan and reported beside the paper's time-based effort;
    # not part of the paper's claims. H1-H3 exactly as above with another dv
    # (analysis/metrics.py): authors_command_effort, the authors' part-1 measure
    # (human command, t >= 2 s), and authors_effort, their part-2/3 measure (joint
    # motion over 0.5 s windows), both weighted by (1 - beta).
    H1_authors_effort:
      <<: *H1
      dv: authors_command_effort
    H2_authors_effort:
      <<: *H2
      dv: authors_effort
    H3_authors_effort:
      <<: *H3
      dv: authors_effort
    # --- end of the secondary dependent variables ---------------------------------
    Likert:
      rule: likert                      # every scale above the neutral point
      test: wilcoxon
      sidedness: one-sided
      alpha: 0.025
      correction: holm
      min_complete:
        n: 6
        reason: >-
          the demo runs 8 participants; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
      neutral: 4.0
