# The paper's user study (DESIGN.md §7) with real participants: the same phases
# as paper.yaml, run one person at a time with `sari session protocols/paper_real.yaml
# --participant P07 --out runs/study`.
#
# A practice phase, then four phases, run in this order for every participant; the robot is never told
# which task a trial is about. Check this file with `sari validate protocols/paper_real.yaml`.
# Values left out take the defaults of study/protocol.py (the resolved protocol,
# defaults included, is stored with every run and fingerprinted by its sha256).

study: paper_real
version: "1"          # a string: quote it
seed: 0               # run seed; every participant's seeds derive from it

scene: {}             # the default table layout (see robot/scene.py SceneConfig)

interface:
  max_speed: 0.15     # end-effector speed at full joystick deflection [m/s]

participants:
  real:
    input: keyboard                   # or joystick; `sari session --input` overrides it
    # Pseudonyms only (never names). Listing them fixes each person's row of the
    # Latin square: counterbalancing is exact for the listed order.
    ids: [P01, P02, P03, P04, P05, P06, P07, P08, P09, P10]

# Condition order is counterbalanced over participants with a balanced Latin
# square, in every phase with more than one condition unless the phase says
# otherwise. A learned model is fit just before its condition's first trial of a
# phase on the data recorded so far, so what it saw differs with the order; the
# counterbalancing spreads that evenly over participants.
counterbalance: true

# What the participant's window shows besides the task, the time left, trial k
# of n and the keys. Showing how much the robot helps (beta, as a bar) tells the
# person when the assistance is on: off, as in the paper's study.
display:
  show_beta: false

phases:
  # Practice: getting used to the keys (or the gamepad) and the view, on two
  # tasks the study does not use, without assistance. Run and recorded like any
  # other phase, marked practice in trials.parquet (column `practice`); the
  # analysis leaves these trials out and no model learns from them.
  - name: practice
    kind: practice
    tasks: [soup_can, glass]
    conditions: [noassist]
    trials_per_task: 2
    order: alternating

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
  # 18 demonstrations of them). Simulated participants do not tire or learn.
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
  synthetic: false  # asked in the terminal at the end of the session, answers checked 1-7
