# Mistake: a misspelt condition.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad, tape]
    conditions: [noassist, sary]
    trials_per_task: 1
