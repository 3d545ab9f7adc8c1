# Mistake: a condition listed twice.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist, noassist]
    trials_per_task: 1
