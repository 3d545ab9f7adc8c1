# The paper's user study (DESIGN.md §7), run with simulated participants.
#
# Four phases run in this order for every participant; the robot is never told
# which task a trial is about. Check this file with `sari validate protocols/paper.yaml`.
# Values left out take the defaults of study/protocol.py (the resolved protocol,
# defaults included, is stored with every run and fingerprinted by its sha256).

study: paper
version: "1"          # a string: quote it
seed: 0               # run seed; every participant's seeds derive from it

scene: {}             # the default table layout (see robot/scene.py SceneConfig)

interface:
  max_speed: 0.15     # end-effector speed at full joystick deflection [m/s]

participants:
  simulated:
    count: 10                         # as many as the paper's in-person study
    # Each participant's default style is drawn from this pool with the
    # participant's own seed, so the group mixes ways of doing a task.
    style_pool: [direct, arc, cautious]
    sigma: 0.1                        # joystick noise per axis [full deflection]
    deadband: 0.05                    # [full deflection]
    delay: 0.2                        # reaction delay [s]
    # When to let go and watch the robot, and when to take over again.
    agree_cos: 0.8
    agree_speed: 0.5
    probe_after: 0.6                  # [s]
    probe_backoff: 2.0
    probe_max: 4.0                    # [s]
    patience: 0.1                     # [s]
    # Slow help is waited for only while the task keeps up with 1.5 times the
    # participant's own time; behind that schedule they push along.
    impatience: 1.5
    # Co-adaptation is off: the paper names it as a limitation it does not model.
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

# Condition order is counterbalanced over participants with a balanced Latin
# square, in every phase with more than one condition unless the phase says
# otherwise. A learned model is fit just before its condition's first trial of a
# phase on the data recorded so far, so what it saw differs with the order; the
# counterbalancing spreads that evenly over participants.
counterbalance: true

phases:
  # Part 1a. The goals the robot knows a priori. The participant first does them
  # alone: these trials are the learned assistant's demonstrations and the No
  # Assist reference time of each task (for the effort metric). They form their
  # own phase so that they always come first, before the counterbalanced pair.
  - name: known_demos
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 3
    order: alternating

  # Part 1b. Bayes (told the goal set) vs. the learned assistant (trained on the
  # demonstrations), in counterbalanced order. H1: ours is no worse than Bayes.
  - name: known
    requires: [known_demos]
    tasks: [notepad, tape]
    conditions: [bayes, sari]
    known_goals: [notepad, tape]
    trials_per_task: 3
    order: alternating
    retrain_every: 0      # evaluate the model trained on the demonstrations as it is
    data_scope: all

  # Part 2. Two tasks the robot has never seen: a goal (cup) and a skill
  # (drawer), 9 trials each, the learned assistant vs. No Assist, retrained
  # every 3 trials. H2: effort with the assistant falls over the rounds.
  # data_scope all: one model learns from everything this participant did, so
  # it has to recognize the task itself. Scope "task" would pick the training
  # data by the task label, i.e. tell the robot the task, which the study must not.
  # Not counterbalanced: the assistant's trials come first so that its learning
  # curve starts with no data of the new tasks (No Assist first would hand it
  # 18 demonstrations of them). Simulated participants vary from trial to trial
  # but do not tire or learn here (practice and fatigue are off above).
  - name: learn
    requires: [known]
    tasks: [cup, drawer]
    conditions: [sari, noassist]
    counterbalance: false
    trials_per_task: 9
    order: blocked
    retrain_every: 3
    data_scope: all

  # Part 3. Back to the first tasks with the final models: No Assist, Ours
  # (task) trained on each task's own data, and Ours (all) trained on all of
  # this participant's data. H3: Ours (all) is no worse than Ours (task).
  - name: revisit
    requires: [learn]
    tasks: [notepad, tape]
    conditions: [noassist, sari_task, sari_all]
    trials_per_task: 3
    order: alternating
    retrain_every: 0      # the final models, not refit here

# The 7-point Likert survey after the last phase: five scales of three items.
survey:
  scales:
    recognize: 3    # the robot understood what I wanted
    replicate: 3    # its help was useful
    return: 3       # it gave control back when it was unsure (trust)
    improve: 3      # it got better with repetition
    prefer: 3       # I would work with it again
  low: 1
  high: 7
  synthetic: true   # simulated participants answer through a synthetic responder (flagged)
  # Their answers follow what each of them experienced (study/trial/survey.py:
  # effort against working alone, pushing against the robot, waiting for slow
  # help, improvement over the rounds), with a person-level bias and ordinal
  # noise. The gains are illustrative, not fitted to people: the Likert verdict
  # stays "not evidence"; `model: uniform` draws independent uniform answers.
  responder:
    model: experience
    bias_sd: 0.5        # person-level bias [Likert points]
    noise_sd: 0.7       # item noise [Likert points]
    effort_gain: 3.0    # points per unit effort saved against No Assist
    conflict_gain: 4.0  # points per unit share of input spent pushing against the robot
    wait_gain: 2.0      # points per unit extra time against No Assist
    improve_gain: 3.0   # points per unit effort taken off from the first round to the last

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
        n: 8
        reason: >-
          10 participants are planned; at most 2 may be incomplete, and the sensitivity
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
        n: 8
        reason: >-
          10 participants are planned; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
      trend: slopes                     # per-participant least-squares slopes; or random_slope
      rounds: {size: 3, count: 3}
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
        n: 8
        reason: >-
          10 participants are planned; at most 2 may be incomplete, and the sensitivity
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
        n: 8
        reason: >-
          10 participants are planned; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
      neutral: 4.0
