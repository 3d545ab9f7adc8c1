# Mistake: known_goals lists a skill.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: known
    tasks: [notepad, drawer]
    conditions: [bayes]
    known_goals: [notepad, drawer]
    trials_per_task: 3
