# Mistake: an unknown style for one task.
study: bad
version: "1"
participants:
  simulated:
    count: 2
    styles: {cup: arc, drawer: wobbly}
phases:
  - name: demos
    tasks: [cup]
    conditions: [noassist]
    trials_per_task: 1
