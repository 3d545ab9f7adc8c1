# Mistake: a misspelt task.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
  - name: learn
    tasks: [cupp]
    conditions: [sari]
    trials_per_task: 3
    retrain_every: 1
