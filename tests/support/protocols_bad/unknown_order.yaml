# Mistake: an order that does not exist.
study: bad
version: "1"
participants:
  simulated: {count: 2}
phases:
  - name: demos
    tasks: [notepad, tape]
    conditions: [noassist]
    trials_per_task: 2
    order: shuffled
