# The ablation of the learned assistant (issue 12): the paper's study (paper.yaml)
# with four variants of the shipped assistant run side by side in every phase
# that has it. Check it with `sari validate protocols/ablation.yaml`; run it with
# `sari run protocols/ablation.yaml --participants 10 --seed 1`, then `sari report RUN`
# (section "Assistant variants").
#
# Variants (the `assistants:` section; each is the shipped `sari` with one change):
# - sari_nogate:     the paper's rule alone: beta from each step's confidence, no
#                    agreement gate (agreement_window 0);
# - sari_window:     the learned part alone, judged over the interaction: the
#                    discriminator's logit averaged over the last 25 input steps
#                    (confidence_window 25), no agreement gate;
# - sari_gateonly:   the agreement gate alone: the discriminator's confidence fixed
#                    at 1, the gate (the shipped agreement_window 25) decides;
# - sari_noresidual: the discriminator without its decoder-residual input.
# Participants, survey and analysis plan are paper.yaml's; the plan repeats H1-H3
# for every variant in the role of "Ours" (H1_nogate, H2_nogate, H3_nogate, ...,
# written with YAML merge keys: `<<: *H1` copies H1 and `conditions` replaces its
# conditions). Every learned phase has `share_data: false`, so each variant meets
# the phase with the same data (the earlier phases) and then learns from its own
# trials only: the shipped assistant's trials of the new tasks never teach a
# variant that runs after it.

study: ablation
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

counterbalance: true

assistants:
  sari_nogate: &nogate
    kind: sari
    config: {arbitration: {agreement_window: 0}}
    label: No gate
  sari_nogate_task: {<<: *nogate, scope: task, label: No gate (task)}
  sari_nogate_all: {<<: *nogate, scope: all, label: No gate (all)}
  sari_gateonly: &gateonly
    kind: sari
    config: {arbitration: {confidence: fixed}}
    label: Gate only
  sari_gateonly_task: {<<: *gateonly, scope: task, label: Gate only (task)}
  sari_gateonly_all: {<<: *gateonly, scope: all, label: Gate only (all)}
  # The authors' choices (gate off in each), alone and combined; known and learn only.
  sari_nolabels:
    kind: sari
    config: {state_noise: 0.0, arbitration: {agreement_window: 0}}
    label: No corrective labels
  sari_positions:
    kind: sari
    config: {disc_input: positions, arbitration: {agreement_window: 0}}
    label: Positions discriminator
  sari_posgate:
    kind: sari
    config: {disc_input: positions, arbitration: {agreement_window: 25}}
    label: Positions discriminator with the gate
  sari_start2s:
    kind: sari
    config: {arbitration: {agreement_window: 0, start_delay: 2.0}}
    label: 2 s human-only start
  sari_neghome:
    kind: sari
    config: {neg_home: true, arbitration: {agreement_window: 0}}
    label: Negatives with the start
  sari_authors:
    kind: sari
    config:
      state_noise: 0.0
      disc_input: positions
      neg_home: true
      arbitration: {agreement_window: 0, start_delay: 2.0}
    label: All four (authors' choices)
  sari_history4:
    kind: sari
    config:
      state_noise: 0.0
      neg_home: true
      arbitration: {agreement_window: 0, start_delay: 2.0}
    label: All but positions (history discriminator)

phases:
  # As in paper.yaml: the known goals done alone (demonstrations, No Assist reference).
  - name: known_demos
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 3
    order: alternating

  # Bayes vs. the shipped assistant and every variant, counterbalanced; each model
  # is trained on the demonstrations alone (share_data: false).
  - name: known
    requires: [known_demos]
    tasks: [notepad, tape]
    conditions:
      - bayes
      - sari
      - sari_nogate
      - sari_gateonly
      - sari_nolabels
      - sari_positions
      - sari_posgate
      - sari_start2s
      - sari_neghome
      - sari_authors
      - sari_history4
    known_goals: [notepad, tape]
    trials_per_task: 3
    order: alternating
    retrain_every: 0
    data_scope: all
    share_data: false

  # The new tasks: every learned assistant first (none sees another's trials of the
  # new tasks), No Assist last, retrained every 3 trials as in paper.yaml.
  - name: learn
    requires: [known]
    tasks: [cup, drawer]
    conditions:
      - sari
      - sari_nogate
      - sari_gateonly
      - sari_nolabels
      - sari_positions
      - sari_posgate
      - sari_start2s
      - sari_neghome
      - sari_authors
      - sari_history4
      - noassist
    counterbalance: false
    trials_per_task: 9
    order: blocked
    retrain_every: 3
    data_scope: all
    share_data: false

  # Back to the first tasks with the final models, each assistant in its task and
  # all flavour (H3 compares the two), trained on every earlier phase.
  - name: revisit
    requires: [learn]
    tasks: [notepad, tape]
    conditions:
      - noassist
      - sari_task
      - sari_all
      - sari_nogate_task
      - sari_nogate_all
      - sari_gateonly_task
      - sari_gateonly_all
    trials_per_task: 3
    order: alternating
    retrain_every: 0
    share_data: false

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

# The registered analysis plan: paper.yaml's (see there for every key), with H1-H3
# repeated for each variant.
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
      magnitude:
        min_reduction: 0.0
        reason: the claim is parity with Bayes; below No Assist is its premise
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
          least 20 % less effort than No Assist (estimated ratio of means)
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
      min_complete:
        n: 8
        reason: >-
          10 participants are planned; at most 2 may be incomplete, and the sensitivity
          Wilcoxon test needs n >= 6 to reach a one-sided p below .025 at all (1/2^n)
    # the paper's rule alone: H1-H3 with sari_nogate in the role of Ours
    H1_nogate:
      <<: *H1
      conditions: {new: sari_nogate, reference: bayes, noassist: noassist}
    H2_nogate:
      <<: *H2
      conditions: {new: sari_nogate, noassist: noassist}
    H3_nogate:
      <<: *H3
      conditions: {new: sari_nogate_all, reference: sari_nogate_task, noassist: noassist}
    # the gate alone: H1-H3 with sari_gateonly in the role of Ours
    H1_gateonly:
      <<: *H1
      conditions: {new: sari_gateonly, reference: bayes, noassist: noassist}
    H2_gateonly:
      <<: *H2
      conditions: {new: sari_gateonly, noassist: noassist}
    H3_gateonly:
      <<: *H3
      conditions: {new: sari_gateonly_all, reference: sari_gateonly_task, noassist: noassist}
    # the authors' choices, gate off: H1 and H2 (they do not run in revisit)
    H1_nolabels: {<<: *H1, conditions: {new: sari_nolabels, reference: bayes, noassist: noassist}}
    H2_nolabels: {<<: *H2, conditions: {new: sari_nolabels, noassist: noassist}}
    H1_positions: {<<: *H1, conditions: {new: sari_positions, reference: bayes, noassist: noassist}}
    H2_positions: {<<: *H2, conditions: {new: sari_positions, noassist: noassist}}
    H1_posgate: {<<: *H1, conditions: {new: sari_posgate, reference: bayes, noassist: noassist}}
    H2_posgate: {<<: *H2, conditions: {new: sari_posgate, noassist: noassist}}
    H1_start2s: {<<: *H1, conditions: {new: sari_start2s, reference: bayes, noassist: noassist}}
    H2_start2s: {<<: *H2, conditions: {new: sari_start2s, noassist: noassist}}
    H1_neghome: {<<: *H1, conditions: {new: sari_neghome, reference: bayes, noassist: noassist}}
    H2_neghome: {<<: *H2, conditions: {new: sari_neghome, noassist: noassist}}
    H1_authors: {<<: *H1, conditions: {new: sari_authors, reference: bayes, noassist: noassist}}
    H2_authors: {<<: *H2, conditions: {new: sari_authors, noassist: noassist}}
    H1_history4: {<<: *H1, conditions: {new: sari_history4, reference: bayes, noassist: noassist}}
    H2_history4: {<<: *H2, conditions: {new: sari_history4, noassist: noassist}}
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
