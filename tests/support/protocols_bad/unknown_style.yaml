# Mistake: an unknown default style.
study: bad
version: "1"
participants:
  simulated:
    count: 2
    style: zigzag
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
