# Mistake: a data scope that does not exist.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: learn
    tasks: [cup]
    conditions: [sari]
    trials_per_task: 3
    retrain_every: 1
    data_scope: session
