# Mistake: an unquoted version (YAML reads 1.0 as a number).
study: bad
version: 1.0
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
