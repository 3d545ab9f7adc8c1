# Mistake: bayes is a condition but known_goals is missing.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: known
    tasks: [notepad, tape]
    conditions: [noassist, bayes]
    trials_per_task: 3
