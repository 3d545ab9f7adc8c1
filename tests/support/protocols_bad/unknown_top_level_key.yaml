# Mistake: a misspelt top-level key.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phasess:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
