# Mistake: dagger may run first (counterbalanced) in the first phase: no data yet.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: first
    tasks: [notepad, tape]
    conditions: [noassist, dagger]
    trials_per_task: 3
