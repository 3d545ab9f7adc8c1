# Mistake: participants gives neither simulated nor real.
study: bad
version: "1"
participants: {}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
