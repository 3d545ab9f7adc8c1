# Mistake: no simulated participants.
study: bad
version: "1"
participants:
  simulated: {count: 0}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
