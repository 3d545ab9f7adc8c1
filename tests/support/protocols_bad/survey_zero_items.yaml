# Mistake: a scale with no items.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trials_per_task: 1
survey:
  scales: {recognize: 3, prefer: 0}
