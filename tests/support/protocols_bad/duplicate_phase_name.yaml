# Mistake: two phases with the same name.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: known
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 3
  - name: known
    tasks: [tape]
    conditions: [noassist]
    trials_per_task: 3
