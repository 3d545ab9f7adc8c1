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
