# Mistake: a style for a task that does not exist.
study: bad
version: "1"
participants:
  simulated:
    count: 2
    styles: {mug: arc}
phases:
  - name: demos
    tasks: [cup]
    conditions: [noassist]
    trials_per_task: 1
