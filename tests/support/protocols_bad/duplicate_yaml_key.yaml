# Mistake: a key given twice in one mapping.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
    trials_per_task: 3
