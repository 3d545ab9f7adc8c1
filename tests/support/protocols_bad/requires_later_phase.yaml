# Mistake: requires a phase that comes later.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: known
    requires: [learn]
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 3
  - name: learn
    tasks: [cup]
    conditions: [noassist]
    trials_per_task: 3
