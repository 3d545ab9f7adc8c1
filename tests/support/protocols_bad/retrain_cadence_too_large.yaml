# Mistake: retrain_every larger than trials_per_task.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: learn
    tasks: [cup, drawer]
    conditions: [sari, noassist]
    trials_per_task: 3
    retrain_every: 4
