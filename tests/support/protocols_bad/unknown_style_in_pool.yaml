# Mistake: an unknown style in the pool.
study: bad
version: "1"
participants:
  simulated:
    count: 2
    style_pool: [direct, arc, hasty]
phases:
  - name: demos
    tasks: [cup]
    conditions: [noassist]
    trials_per_task: 1
