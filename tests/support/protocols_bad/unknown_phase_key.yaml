# Mistake: a misspelt phase key.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad]
    conditions: [noassist]
    trails_per_task: 1
