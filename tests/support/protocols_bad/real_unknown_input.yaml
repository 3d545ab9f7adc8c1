# Mistake: an input device that does not exist.
study: bad
version: "1"
participants:
  real: {input: mouse}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
