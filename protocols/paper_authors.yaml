# The paper's user study as its authors ran it (DESIGN.md §5, §7), with their
# public code's Ours and Bayes (`recipe: authors`, assist/authors/), beside
# paper.yaml, which runs sari's. Differences from paper.yaml, and only these:
# - Ours, Ours (task), Ours (all) and Bayes are the authors' recipe (variants below);
# - the new tasks are first done 3 times without assistance (phase learn_demos):
#   the robot never assists a task it has no data of, as in the paper's part 2,
#   so the learned assistant's rounds are trained after 3, 6 and 9 interactions
#   of each new task (paper.yaml assists from round 1, with no data of it);
# - the plan is paper.yaml's, its hypotheses about these conditions, plus the
#   authors' effort measures as registered secondary dependent variables.
# docs/authors_recipe.md lists each choice and where the authors' code left one open.
#
# Four phases run in this order for every participant; the robot is never told
# which task a trial is about. Check this file with `sari validate protocols/paper.yaml`.
# Values left out take the defaults of study/protocol.py (the resolved protocol,
# defaults included, is stored with every run and fingerprinted by its sha256).

study: paper_authors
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
  # Part 1a, as paper.yaml: No Assist demonstrations and reference times.
  - name: known_demos
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 3
    order: alternating

  # Part 1b, as paper.yaml, with the authors' Bayes and Ours.
  - name: known
    requires: [known_demos]
    tasks: [notepad, tape]
    conditions: [bayes_authors, ours_authors]
    known_goals: [notepad, tape]
    trials_per_task: 3
    order: alternating
    retrain_every: 0
    data_scope: all

  # Part 2a, the authors' procedure: the first 3 trials of each new task are
  # recorded without assistance, before the robot ever assists it.
  - name: learn_demos
    requires: [known]
    tasks: [cup, drawer]
    conditions: [noassist]
    trials_per_task: 3
    order: blocked

  # Part 2b, as paper.yaml; the first round's model has the 3 demonstrations above.
  - name: learn
    requires: [learn_demos]
    tasks: [cup, drawer]
    conditions: [ours_authors, noassist]
    counterbalance: false
    trials_per_task: 9
    order: blocked
    retrain_every: 3
    data_scope: all

  # Part 3, as paper.yaml.
  - name: revisit
    requires: [learn]
    tasks: [notepad, tape]
    conditions: [noassist, ours_authors_task, ours_authors_all]
    trials_per_task: 3
    order: alternating
    retrain_every: 0

# The authors' implementation of each method (assist/authors/): recipe authors,
# every choice at their code's value (docs/authors_recipe.md).
assistants:
  ours_authors: &ours
    kind: sari
    recipe: authors
    label: Ours (authors)
  ours_authors_task: {<<: *ours, scope: task, label: "Ours (task, authors)"}
  ours_authors_all: {<<: *ours, scope: all, label: "Ours (all, authors)"}
  bayes_authors:
    kind: bayes
    recipe: authors
    label: Bayes (authors)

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
      conditions: {new: ours_authors, reference: bayes_authors, noassist: noassist}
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
      conditions: {new: ours_authors, noassist: noassist}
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
      conditions: {new: ours_authors_all, reference: ours_authors_task, noassist: noassist}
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
    # Registered with the plan, reported beside the paper's time-based effort, not
    # part of the paper's claims. analysis/metrics.py: authors_command_effort is
    # their part-1 measure (human command, t >= 2 s), authors_effort their part-2/3
    # measure (joint motion over 0.5 s windows); both weighted by (1 - beta).
    H1_authors_effort:
      <<: *H1
      dv: authors_command_effort
    H2_authors_effort:
      <<: *H2
      dv: authors_effort
    H3_authors_effort:
      <<: *H3
      dv: authors_effort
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
